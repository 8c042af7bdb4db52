"""A survey split across two robots in the twin: each drives its part from its own dock and back, the
coverage is the union of what they saw, the record says who saw what, and the split's longest route is
shorter than one robot's tour of the same viewpoints."""

from __future__ import annotations

import pytest

from bimnav.app.services.survey import SurveyRequest
from bimnav.app.services.survey_fleet import FleetSurvey
from bimnav.cli import main
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Localization, SiteStore
from bimnav.survey import plan_survey

OFFICES = ("BUREAU 201", "BUREAU 202", "BUREAU 203", "BUREAU 204")


@pytest.fixture(scope="module")
def demo_path(tmp_path_factory):
    return write_demo_building(tmp_path_factory.mktemp("fleet-survey") / "demo.ifc")


def test_two_robots_survey_four_offices_from_their_own_docks_and_share_what_they_see(demo_path, tmp_path):
    building = load_building(demo_path)
    state = tmp_path / "site.db"
    survey = FleetSurvey(building, SurveyRequest(rooms=OFFICES, localization=Localization.TRUTH, state=state), 2)
    plans = survey.plan.plans
    assert len({d.id for d in survey.docks}) == 2 and all(len(p.stops) > 2 for p in plans)  # each has a share
    alone = plan_survey(survey.fleet.grid, survey.index, start=plans[0].stops[0].pose, room_ids=OFFICES)
    assert survey.plan.makespan < 0.8 * alone.cost
    result = survey.run()
    assert result.outcome == "SUCCEEDED", result.reason
    assert all(part.home for part in result.robots) and result.robot_collisions == result.collisions == 0
    for room in result.rooms:
        assert room.reached and room.seen_by, room
        # the fleet's coverage is the union of each robot's: no less than any one's, no more than their sum
        assert max(room.seen_by.values()) <= room.coverage <= min(1.0, sum(room.seen_by.values())) + 1e-3
    assert {robot for room in result.rooms for robot in room.seen_by} == {"r1", "r2"}
    store = SiteStore(state)
    try:
        (run,) = store.survey_runs()
    finally:
        store.close()
    assert run["run"] == result.run == 1
    assert {r["label"]: r["seen_by"] for r in run["record"]["rooms"]} == {r.label: r.seen_by for r in result.rooms}


@pytest.mark.parametrize(("flags", "message"), [
    (["--robots", "2", "--resume"], "--resume drives one robot's survey: leave it out with --robots 2"),
    (["--robots", "11"], "a survey is split across 1 to 10 robots, got 11"),
])
def test_a_survey_of_several_robots_refuses_what_it_cannot_do_in_one_line(demo_path, tmp_path, capsys, flags, message):
    code = main(["survey", str(demo_path), *flags, "--state", str(tmp_path / "s.db")])
    assert code == 2
    assert capsys.readouterr().err == f"bimnav: error: {message}\n"
