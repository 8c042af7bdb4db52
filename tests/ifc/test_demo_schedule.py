"""The demo being built (bimnav.ifc.demo_schedule): its schedule reads back from the model as the plan wrote
it, and each week's file holds what the site has built by that Friday evening, worked out here by hand from
the schedule's table (tasks from Monday 09:00 of their first week to Friday 17:00 of their last, a running
task's elements built in their order, the share of its time gone rounded down), read back by bimnav's reader."""

from __future__ import annotations

import json

import ifcopenshell
import pytest

from bimnav.building import demo as layout
from bimnav.building import demo_schedule as plan
from bimnav.ifc import load_building
from bimnav.ifc.demo import _guid
from bimnav.ifc.demo_schedule import TRUTH, demo_schedule, week_end, write_build_series, write_scheduled_demo

EXTERIOR = ["W-EXT-W", "W-EXT-N", "W-EXT-E", "W-EXT-S1", "W-EXT-S2"]
CORE = ["W-OUEST", "W-EST"]
NORTH = ["W-NORD", "W-HALL-N", "W-B201-B202", "W-B202-B203", "W-B203-B204"]
SOUTH = ["W-SUD", "W-HALL-S", "W-HALL-S-GLASS", "W-ESSAI-LOCAL", "W-LOCAL-REUNION"]


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    folder = tmp_path_factory.mktemp("series")
    design = write_scheduled_demo(folder / "design.ifc")
    return design, write_build_series(folder / "weeks", plan.WEEKS), folder / "weeks"


def test_the_scheduled_demo_reads_back_with_its_schedule(series):
    design, _, _ = series
    building = load_building(design)
    assert building.schedule == demo_schedule() and building.schedule.name == plan.SCHEDULE_NAME
    cl2 = building.schedule.task("CL.2")
    assert (cl2.start.isoformat(), cl2.finish.isoformat()) == ("2026-04-06T09:00:00", "2026-04-17T17:00:00")
    assert building.schedule.task(cl2.parent).identification == "CL"
    # every wall, door, column, window and curtain-wall part of the ground floor is built by one task
    ground = {w.id for w in building.walls} | {d.id for d in building.doors} | {c.id for c in building.columns} \
        | {w.id for w in building.windows}
    assert ground == set(building.schedule.producer)


def _walls(building) -> set[str]:
    return {w.name for w in building.walls if w.parent is None}


@pytest.mark.parametrize(("week", "walls", "doors", "columns", "curtain_parts"), [
    # week 1: the envelope's first wall (4 d 8 h of its 11 d 8 h: 1 of 5)
    (1, EXTERIOR[:1], [], 0, 0),
    # week 3: the structure done; nothing else started
    (3, EXTERIOR + CORE, [], 4, 0),
    # week 9: all walls (the south partitions, a week late, done in week 8); the north doors done; of the
    # south and core doors (a week late: weeks 9-10), 3 of 10
    (9, EXTERIOR + CORE + NORTH + SOUTH, ["D07", "D08", "D09", "D10", "D15", "D01", "D02", "D03"], 4, 41),
])
def test_each_week_holds_what_the_site_has_built_by_its_friday(series, week, walls, doors, columns, curtain_parts):
    design, weeks, _ = series
    built = load_building(weeks[week - 1])
    assert _walls(built) == set(walls)
    assert {d.name for d in built.doors} == set(doors)
    assert len(built.columns) == columns and sum(w.parent is not None for w in built.walls) == curtain_parts
    # what stands keeps its GlobalId; a built wall's door not hung leaves a doorway
    assert {w.id for w in built.walls if w.parent is None} == {_guid(f"IfcWall:{name}") for name in walls}
    hosts = {d.name: d.wall for d in layout.DOORS}
    doorways = sum(1 for name, wall in hosts.items() if wall in walls and name not in doors)
    assert sum(o.link_source.value == "wall_opening" for o in built.openings) >= min(doorways, 1)


def test_the_truth_says_each_element_s_state_as_its_file_has_it_and_each_task_s_percent(series):
    _, weeks, folder = series
    truth = json.loads((folder / TRUTH).read_text(encoding="utf-8"))["weeks"]
    assert [w["file"] for w in truth] == [p.name for p in weeks]
    for week, path in zip(truth, weeks):
        model = ifcopenshell.open(str(path))
        present = {e.GlobalId for e in model.by_type("IfcElement")}
        assert all((e["state"] == "built") == (e["id"] in present) for e in week["elements"])
        assert week["date"] == week_end(week["week"]).isoformat()
    week7 = {t["identification"]: t for t in truth[6]["tasks"]}
    # the south partitions: all of them planned by week 7; on site, a week late, 1 of 5
    assert week7["CL.2"]["planned_percent"] == 100.0 and week7["CL.2"]["percent_complete"] == 20.0
    assert week7["CL.1"]["percent_complete"] == week7["CL.1"]["planned_percent"] == 100.0
    assert week7["CL"]["percent_complete"] == 60.0  # 6 of the 10 partitions


def test_past_the_schedule_every_element_is_built(tmp_path):
    (last,) = write_build_series(tmp_path, 10)[-1:]
    truth = json.loads((tmp_path / TRUTH).read_text(encoding="utf-8"))["weeks"][-1]
    assert last.name == "week-10.ifc" and {e["state"] for e in truth["elements"]} == {"built"}
    assert all(t["percent_complete"] == 100.0 for t in truth["tasks"])
