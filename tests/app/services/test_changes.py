"""Two survey runs compared: findings new / still / resolved, assets moved beyond their uncertainty,
rooms not seen; on hand-made records (the answer written out) and on three real surveys of the demo."""

from __future__ import annotations

import pytest

from bimnav.app.services.changes import compare, select_runs
from bimnav.building import demo as layout
from bimnav.errors import BimnavError
from conftest import DEMO_SURVEYS

SQUARE = "POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))"
NEAR = "POLYGON ((1.2 0, 2 0, 2 1, 1.2 1, 1.2 0))"  # 0.2 m from SQUARE: the same place
FAR = "POLYGON ((5 5, 6 5, 6 6, 5 6, 5 5))"


def _deviation(id_, kind, element, footprint=SQUARE):
    return {"id": id_, "kind": kind, "element": element, "footprint_wkt": footprint, "confidence": 0.9, "summary": id_}


def _room(id_, reached):
    return {"id": id_, "label": id_.upper(), "coverage": 0.95 if reached else 0.2, "reached": reached, "reason": ""}


def test_findings_are_new_still_or_resolved_by_id_or_by_place():
    before = {"deviations": [_deviation("wall_not_built:W1", "wall_not_built", "W1"),
                             _deviation("extra_partition:a", "extra_partition", None),
                             _deviation("door_blocked:D1", "door_blocked", "D1", FAR)]}
    after = {"deviations": [_deviation("wall_not_built:W1", "wall_not_built", "W1"),
                            _deviation("extra_partition:b", "extra_partition", None, NEAR),  # same place, new id
                            _deviation("door_closed:D2", "door_closed", "D2", FAR)]}
    found = {(c.kind, c.status, c.element) for c in compare(before, after)}
    assert found == {("wall_not_built", "still", "W1"), ("extra_partition", "still", None),
                     ("door_closed", "new", "D2"), ("door_blocked", "resolved", "D1")}


def test_an_asset_moved_only_beyond_its_uncertainty():
    def asset(id_, x, std):
        return {"id": id_, "x": x, "y": 0.0, "std_x": std, "std_y": std, "space": "R1"}

    before = {"assets": [asset("A", 0.0, 0.05), asset("B", 0.0, 0.5), asset("C", 0.0, 0.01)]}
    after = {"assets": [asset("A", 0.5, 0.05), asset("B", 0.5, 0.5), asset("C", 0.05, 0.01), asset("D", 9.0, 0.1)]}
    moved = [c for c in compare(before, after) if c.kind == "asset_moved"]
    # A: 0.5 m against 2 × 0.1 m; B: 0.5 m within 2 × 1.0 m; C: 5 cm, under the 0.1 m floor; D: new, not moved
    assert [(c.asset, c.evidence["moved_m"]) for c in moved] == [("A", 0.5)]


def test_a_room_not_seen_is_new_once_and_still_after():
    found = compare({"rooms": [_room("r1", True), _room("r2", False)]},
                    {"rooms": [_room("r1", False), _room("r2", False), _room("r3", True)]})
    assert {(c.room, c.status) for c in found} == {("r1", "new"), ("r2", "still")}


def test_a_room_seen_to_its_target_after_a_run_that_did_not_is_resolved():
    found = compare({"rooms": [_room("r1", False), _room("r2", False), _room("r3", True)]},
                    {"rooms": [_room("r1", True), _room("r2", False), _room("r3", True), _room("r4", True)]})
    assert {(c.room, c.status) for c in found} == {("r1", "resolved"), ("r2", "still")}


def test_a_finding_change_names_its_place_in_its_runs_list_but_not_in_json():
    """*until*'s index for a finding there, *since*'s for one resolved."""
    before = {"deviations": [_deviation("wall_not_built:W1", "wall_not_built", "W1"),
                             _deviation("door_blocked:D1", "door_blocked", "D1", FAR)]}
    after = {"deviations": [_deviation("door_closed:D2", "door_closed", "D2", "POINT (30 30)"),
                            _deviation("wall_not_built:W1", "wall_not_built", "W1")]}
    found = {(c.element, c.status): c.source for c in compare(before, after)}
    assert found == {("D2", "new"): 0, ("W1", "still"): 1, ("D1", "resolved"): 1}
    found = {(c.element, c.status): c for c in compare(before, after)}
    assert "source" not in found[("W1", "still")].to_dict()


def test_the_runs_compared_default_to_the_last_two_and_unknown_ones_are_named():
    runs = [{"run": n, "record": {}} for n in (1, 2, 3)]
    assert [r["run"] for r in select_runs(runs, None, None)] == [2, 3]
    assert [r["run"] for r in select_runs(runs, 1, None)] == [1, 3]
    assert [r["run"] for r in select_runs(runs, None, 2)] == [1, 2]
    with pytest.raises(BimnavError, match="no survey run 7"):
        select_runs(runs, 7, None)
    with pytest.raises(BimnavError, match="not before"):
        select_runs(runs, 3, 2)
    with pytest.raises(BimnavError, match="two survey runs; the site state has 1"):
        select_runs(runs[:1], None, None)


@pytest.fixture(scope="module")
def three_surveys(demo_building, demo_survey_runs, tmp_path_factory):
    """The demo's two shared survey runs (run 1 in its design world, run 2 in its as-built variant) and
    run 3 (seed 2) in the as-built world again: the design, the as-built model and the runs' records."""
    from bimnav.app.services.survey import SurveyRequest, run_survey
    from bimnav.navigation import Site, SiteStore

    state, as_built = demo_survey_runs(tmp_path_factory.mktemp("three-surveys"))
    assert run_survey(demo_building, SurveyRequest(world=as_built, seed=2, state=state)).run == 3
    site = Site(demo_building, store=SiteStore(state))
    try:
        return demo_building, as_built, site.survey_runs()
    finally:
        site.close()


@pytest.mark.slow
@DEMO_SURVEYS
def test_three_surveys_of_the_demo_find_the_wall_the_partition_and_the_blocked_door_as_new_once(three_surveys):
    """1 → 2 has the wall not built, the extra partition and the door blocked by pallets as new (as the two
    files differ); 2 → 3 (the same as-built world) nothing new or resolved."""
    design, as_built, runs = three_surveys
    first = compare(*(r["record"] for r in select_runs(runs, 1, 2)))
    new = {(c.kind, c.element) for c in first if c.status == "new"}
    missing = {w.id for w in design.walls} - {w.id for w in as_built.walls}
    assert {("wall_not_built", w) for w in missing} <= new
    assert any(kind == "extra_partition" for kind, _ in new)
    door = design.door(layout.AS_BUILT_BLOCKED_DOOR).id
    assert ("door_blocked", door) in new or ("door_closed", door) in new
    last = compare(*(r["record"] for r in select_runs(runs, None, None)))
    assert [c for c in last if c.status in ("new", "resolved") and c.kind != "room_not_seen"] == []


def test_a_finding_seen_as_several_is_still_and_one_by_id_is_never_taken_by_a_neighbour():
    box_ = _deviation("new-1", "new_element", "new-1")
    face = _deviation("new-9", "new_element", "new-9", NEAR)  # another face of the same box, 0.2 m off
    before = {"new_elements": [box_, _deviation("new-5", "new_element", "new-5", FAR)]}
    # new-10 lies by new-5's place and is listed first; new-5 is there still, under its id
    after = {"new_elements": [_deviation("new-10", "new_element", "new-10", FAR), box_, face,
                              _deviation("new-5", "new_element", "new-5", FAR)]}
    assert {(c.element, c.status) for c in compare(before, after)} == \
        {("new-10", "still"), ("new-1", "still"), ("new-9", "still"), ("new-5", "still")}
    assert {(c.element, c.status) for c in compare(after, {"new_elements": [face]})} == \
        {("new-9", "still"), ("new-10", "resolved"), ("new-5", "resolved")}  # new-1: its place seen in new-9


def test_walls_side_by_side_are_two_findings_and_a_door_closed_then_blocked_is_one():
    before = {"deviations": [_deviation("wall_not_built:W1", "wall_not_built", "W1"),
                             _deviation("door_closed:D1", "door_closed", "D1", FAR)]}
    after = {"deviations": [_deviation("wall_not_built:W2", "wall_not_built", "W2", NEAR),
                            _deviation("door_blocked:D1", "door_blocked", "D1", FAR)]}
    found = {(c.kind, c.status, c.element) for c in compare(before, after)}
    assert found == {("wall_not_built", "new", "W2"), ("wall_not_built", "resolved", "W1"),
                     ("door_blocked", "still", "D1")}
