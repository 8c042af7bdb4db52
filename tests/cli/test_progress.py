"""``bimnav progress``: a site state whose last run saw the demo in week 7 of its build series (the states
as the week's truth has them, for what a lidar judges) gives the issue's JSON fields, the late south
partitions behind on that Friday, DIR/progress.json and DIR/elements.csv; a bad run or state is one line."""

from __future__ import annotations

import csv
import json

import pytest

from bimnav.ifc import load_building
from bimnav.ifc.demo_schedule import write_scheduled_demo, write_week
from bimnav.navigation import SiteStore
from conftest import bimnav_cli as bimnav

JUDGED = {"IfcWall", "IfcColumn", "IfcMember"}


@pytest.fixture(scope="module")
def surveyed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("progress")
    design = write_scheduled_demo(folder / "design.ifc")
    truth = write_week(folder / "week-07.ifc", 7)
    glass = {w.id for w in load_building(design).walls if w.is_glass}
    states = {e["id"]: {"state": e["state"] if e["class"] in JUDGED and e["id"] not in glass else "not_judged",
                        "evidence": {}} for e in truth["elements"]}
    store = SiteStore(folder / "site.db")
    store.record_survey_run(0.0, 1.0, {"rooms": [], "element_states": states})
    store.close()
    return design, folder / "site.db", truth


def _sides(footprint):
    """The sides of ``footprint``'s minimum rotated rectangle, as pairs of shapely points."""
    from shapely.geometry import Point

    corners = [Point(c) for c in footprint.minimum_rotated_rectangle.exterior.coords]
    return list(zip(corners, corners[1:]))


def test_progress_json_has_the_issue_s_fields_and_the_late_task_behind(surveyed, tmp_path):
    design, state, truth = surveyed
    out = bimnav("progress", design, "--state", state, "--json", "--date", truth["date"], "-o", tmp_path / "p")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert {"date", "elements", "tasks"} <= set(report) and report["date"] == truth["date"]
    assert set(report["elements"][0]) >= {"id", "class", "state", "task"}
    assert set(report["tasks"][0]) >= {"id", "name", "planned_start", "planned_finish", "elements", "built",
                                       "not_built", "not_observed", "percent_complete", "behind"}
    tasks = {t["identification"]: t for t in report["tasks"]}
    # 1 of its 4 opaque walls built, by length: each wall's length its footprint's longest side
    walls = {w.id: w for w in load_building(design).walls if not w.is_glass}
    sides = {i: max(a.distance(b) for a, b in _sides(w.footprint)) for i, w in walls.items()}
    cl2 = [e for e in truth["elements"] if e["task"] == tasks["CL.2"]["id"] and e["id"] in walls]
    assert len(cl2) == 4 and sum(e["state"] == "built" for e in cl2) == 1
    share = 100 * sum(sides[e["id"]] for e in cl2 if e["state"] == "built") / sum(sides[e["id"]] for e in cl2)
    assert tasks["CL.2"]["behind"] and tasks["CL.2"]["percent_complete"] == pytest.approx(share, abs=0.05)
    assert (tasks["CL.2"]["basis"], tasks["CL.2"]["observed_share"], tasks["CL.2"]["measured"]) == ("observed", 1.0, 4)
    assert not tasks["CL.1"]["behind"] and tasks["CL.1"]["percent_complete"] == 100.0
    assert tasks["ME.1"]["percent_complete"] is None  # doors: not judged
    assert json.loads((tmp_path / "p" / "progress.json").read_text(encoding="utf-8")) == report
    with (tmp_path / "p" / "elements.csv").open(encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["id"] for r in rows] == [e["id"] for e in report["elements"]]
    assert [r["length_m"] for r in rows] == [str(e["length_m"] or "") for e in report["elements"]]
    assert {"index.html", "curves.png", "states-1.png", "progress.bcf", "progress.ifc"} <= {
        p.name for p in (tmp_path / "p").iterdir()}  # what each holds: tests/app/exports, tests/ifc
    table = bimnav("progress", design, "--state", state, "--date", truth["date"]).stdout
    assert any(line.strip().startswith("Cloisons – zone sud") and line.endswith("behind")
               for line in table.splitlines())


def test_a_run_or_a_state_that_is_not_there_is_one_line(surveyed, tmp_path):
    design, state, _ = surveyed
    for args, message in (((design, "--state", state, "--run", "9"), "no survey run 9 in the site state"),
                          ((design, "--state", tmp_path / "none.db"), "no such site state file"),
                          ((design, "--state", state, "--date", "Friday"), "'Friday' is no date")):
        out = bimnav("progress", *args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
        assert message in out.stderr.strip().splitlines()[-1]  # a parse error follows the usage, as argparse has it
    for args in ((design, "--state", state, "--run", "9"), (design, "--state", tmp_path / "none.db")):
        assert len(bimnav("progress", *args).stderr.strip().splitlines()) == 1


@pytest.mark.slow  # a whole survey in the twin
def test_a_survey_of_week_5_judges_elements_as_the_week_s_file_has_them(tmp_path):
    design = write_scheduled_demo(tmp_path / "design.ifc")
    truth = write_week(tmp_path / "week-05.ifc", 5)
    survey = bimnav("survey", design, "--world", tmp_path / "week-05.ifc", "--state", tmp_path / "site.db")
    assert survey.returncode == 0, survey.stderr
    out = bimnav("progress", design, "--state", tmp_path / "site.db", "--json", "--date", truth["date"])
    report = json.loads(out.stdout)
    expected = {e["id"]: e["state"] for e in truth["elements"]}
    verdicts = [(expected[e["id"]], e["state"]) for e in report["elements"] if e["state"] in ("built", "not_built")]
    assert verdicts and all(t == s for t, s in verdicts)  # every verdict given is the truth
    assert {s for _, s in verdicts} == {"built", "not_built"}  # the late south partitions seen missing
    walls = load_building(design).walls
    opaque = {w.id for w in walls if not w.is_glass and w.parent is None}
    judged_walls = [e for e in report["elements"] if e["id"] in opaque]
    assert sum(e["state"] in ("built", "not_built") for e in judged_walls) >= 0.75 * len(judged_walls)
