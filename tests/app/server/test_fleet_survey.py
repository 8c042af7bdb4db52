"""A survey given to the fleet of one server: to a robot by id, to any (the free robot whose tour is
cheapest from where it stands), or split across the free robots, each driving its part from where it
stands, recorded once with each robot's part."""

from __future__ import annotations

import math

import pytest
from mcap.reader import make_reader

from bimnav.app.server.fleet import Fleet
from bimnav.app.server.fleet_survey import start_survey
from bimnav.app.services.survey import SurveyRequest, plan_tour
from bimnav.errors import BimnavError, BusyError, UnknownRobotError
from bimnav.grid import RoomIndex
from bimnav.navigation import Site, SiteStore
from small_buildings import two_rooms


@pytest.fixture
def fleet(tmp_path):
    made = Fleet.twins(Site(two_rooms(), store=SiteStore(tmp_path / "site.db")), 2, localization="truth")
    yield made
    made.close()


def _until_recorded(fleet: Fleet, max_ticks: int = 20_000) -> dict:
    for _ in range(max_ticks):
        if fleet.survey.record is not None:
            return fleet.survey.record
        fleet.step(fleet.first.runtime.dt_s)
    raise AssertionError(fleet.survey.status())


def test_a_survey_for_all_is_split_across_the_robots_each_from_where_it_stands_and_recorded_once(fleet, tmp_path):
    assert {n: s.placed.label for n, s in fleet.robots.items()} == {"r1": "West", "r2": "East"}
    assert start_survey(fleet, SurveyRequest(), "all") == ["r1", "r2"]
    split = fleet.survey
    for session, part in zip(fleet.robots.values(), split.plan.plans):
        assert session.surveys.run.plan is part and session.busy  # each drives its own part
        pose = session.runtime.poses.pose()
        for stop in (part.stops[0], part.stops[-1]):  # from where it stands and back there
            assert math.dist(stop.pose.xy, pose.xy) < 0.3
    assert sorted(len(p.stops) - 2 for p in split.plan.plans) == [1, 1]  # a viewpoint each: its own room's
    record = _until_recorded(fleet)
    assert record["outcome"] == "SUCCEEDED" and split.status()["state"] == "ENDED"
    parts = [(p["robot"], p["dock"], p["home"], p["outcome"]) for p in record["robots"]]
    assert parts == [("r1", "West", True, "SUCCEEDED"), ("r2", "East", True, "SUCCEEDED")]
    for room in record["rooms"]:  # seen by the fleet: at least what either robot saw, at most what both did
        shares = room["seen_by"].values()
        assert room["reached"] and max(shares) - 1e-3 <= room["coverage"] <= min(1.0, sum(shares)) + 1e-3
    runs = fleet.first.site.survey_runs()  # one run in the site state, with each robot's part
    assert [r["run"] for r in runs] == [split.run] and runs[0]["record"]["robots"] == record["robots"]
    log = tmp_path / "site-surveys" / record["log"]  # one MCAP log, each robot's topics under its namespace
    with log.open("rb") as stream:
        topics = {c.topic for c in make_reader(stream).get_summary().channels.values()}
    assert topics == {"/map", *(f"/{r}/{t}" for r in ("r1", "r2") for t in ("robot/pose", "plan", "scan"))}
    assert not any(s.busy for s in fleet.robots.values())


def test_a_survey_for_any_goes_to_the_free_robot_whose_tour_is_cheapest(fleet):
    request = SurveyRequest(rooms=("East",), dock="East")
    building = fleet.first.building
    costs = {}  # the oracle: each robot's own tour from where it stands, its cost at its top speed
    for name, session in fleet.robots.items():
        runtime = session.runtime
        index = RoomIndex(runtime.grid.frame, list(building.spaces))
        plan = plan_tour(session.site, runtime, request, index, start=runtime.poses.pose(),
                         end=building.space("East"), rooms=["E"])
        costs[name] = plan.cost / session.site.robot.max_speed_mps
    assert costs["r1"] > costs["r2"]  # r2 stands in East already
    assert start_survey(fleet, request, "any") == ["r2"]
    assert fleet.robots["r2"].surveys.running and not fleet.robots["r1"].busy and fleet.survey is None


def test_a_busy_or_unknown_robot_is_refused_and_all_takes_the_free_ones(fleet):
    r1 = fleet.robots["r1"]
    r1.move("East")
    assert r1.busy
    with pytest.raises(BusyError, match="busy"):
        start_survey(fleet, SurveyRequest(), "r1")
    with pytest.raises(BusyError, match="robot r1 is busy"):
        start_survey(fleet, SurveyRequest(), ["r2", "r1"])
    with pytest.raises(UnknownRobotError, match="no robot 'r9' in this fleet: it has r1, r2"):
        start_survey(fleet, SurveyRequest(), ["r1", "r9"])
    with pytest.raises(BimnavError, match="split across 2 to 10 robots, got 0"):
        start_survey(fleet, SurveyRequest(), [])
    assert not fleet.robots["r2"].busy  # nothing was started by a refused request
    assert start_survey(fleet, SurveyRequest(), "all") == ["r2"]  # the only free robot: a survey of its own
    with pytest.raises(BusyError, match="no robot is free to survey"):
        start_survey(fleet, SurveyRequest(), "all")
