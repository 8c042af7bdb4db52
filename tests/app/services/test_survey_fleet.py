"""A survey split across two robots in the twin: each drives its part from its own dock and back, the
split weighs each robot's travel time, the coverage is the union of what they saw, the record says who
saw what, the split's longest route is shorter than one robot's tour of the same viewpoints, a survey cut
short resumes with each robot's stops left, and each run leaves one MCAP log."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from bimnav.app.services.survey import SurveyRequest
from bimnav.app.services.survey_fleet import FleetSurvey
from bimnav.app.services.twin import start_pose
from bimnav.building.robot_spec import JACKAL, LEGGED
from bimnav.cli import main
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Localization, SiteStore
from bimnav.survey import plan_survey, travel_costs, travel_grid

OFFICES = ("BUREAU 201", "BUREAU 202", "BUREAU 203", "BUREAU 204")


@pytest.fixture(scope="module")
def demo_path(tmp_path_factory):
    return write_demo_building(tmp_path_factory.mktemp("fleet-survey") / "demo.ifc")


def _read_log(path):
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [(c.topic, decoded) for _, c, _, decoded in reader.iter_decoded_messages()]


def test_two_robots_of_two_profiles_survey_four_offices_cut_short_and_resumed_sharing_what_they_see(demo_path, tmp_path):
    building = load_building(demo_path)
    state = tmp_path / "site.db"
    request = SurveyRequest(rooms=OFFICES, localization=Localization.TRUTH, state=state)
    passed: list[str] = []

    def cut(robot, stop, stops, label, share):  # as Ctrl-C would, once the fleet has passed three stops
        passed.append(robot)
        if len(passed) == 3:
            raise KeyboardInterrupt

    survey = FleetSurvey(building, request, 2, (JACKAL, LEGGED), progress=cut)
    plans = survey.plan.plans
    assert len({d.id for d in survey.docks}) == 2 and all(len(p.stops) > 2 for p in plans)  # each has a share
    # the split is in time: each part's cost is its route's travel cost on its own robot's grid over its speed
    for runtime, plan in zip(survey.fleet.runtimes.values(), plans):
        robot = runtime.site.robot
        costs = travel_costs(travel_grid(runtime.grid, robot), np.array([s.cell for s in plan.stops]))
        assert plan.cost == pytest.approx(sum(costs[i, i + 1] for i in range(len(plan.stops) - 1)) / robot.max_speed_mps)
    assert [rt.site.robot.name for rt in survey.fleet.runtimes.values()] == ["jackal", "legged"]
    alone = plan_survey(survey.fleet.grid, survey.index, start=plans[0].stops[0].pose, room_ids=OFFICES)
    assert survey.plan.makespan < 0.8 * alone.cost
    parts = {name: [s.room_id for s in plan.stops[1:-1]] for name, plan in zip(survey.drivers, plans)}
    with pytest.raises(KeyboardInterrupt):
        survey.run()
    store = SiteStore(state)
    try:
        held = store.survey_progress()
    finally:
        store.close()
    assert held is not None and held["plan"]["robots"] == ["r1", "r2"]
    for name, part in held["plan"]["parts"].items():  # each robot's stops not yet reached, in its order
        assert [room for room, _, _ in part["left"]] == parts[name][passed.count(name):]

    resumed = FleetSurvey(building, replace(request, resume=True), 2, (JACKAL, LEGGED))
    for name, plan in zip(resumed.drivers, resumed.plan.plans):
        assert [s.room_id for s in plan.stops[1:-1]] == parts[name][passed.count(name):]
    result = resumed.run()
    assert result.outcome == "SUCCEEDED", result.reason
    assert result.resumed == sorted(held["done"])
    assert all(part.home for part in result.robots) and result.robot_collisions == result.collisions == 0
    for room in result.rooms:
        assert room.reached, room
        if room.id in held["done"]:  # seen before the cut: what the fleet saw is not driven again
            assert room.coverage >= held["done"][room.id]
        else:  # the fleet's coverage is the union of each robot's: no less than any one's, no more than their sum
            assert max(room.seen_by.values()) <= room.coverage <= min(1.0, sum(room.seen_by.values())) + 1e-3
    store = SiteStore(state)
    try:
        (run,) = store.survey_runs()
        assert store.survey_progress() is None  # done with
    finally:
        store.close()
    assert run["run"] == result.run == 1 and run["record"]["resumed"] == result.resumed
    assert {r["label"]: r["seen_by"] for r in run["record"]["rooms"]} == {r.label: r.seen_by for r in result.rooms}
    # one MCAP log a run, each robot's topics under its namespace, the site's map once
    logs = sorted((tmp_path / "site-surveys").glob("survey-*.mcap"))
    assert len(logs) == 2 and run["record"]["log"] == result.log == logs[-1].name
    messages = _read_log(logs[-1])
    assert {topic for topic, _ in messages} == {"/map", *(f"/{r}/{t}" for r in ("r1", "r2")
                                                          for t in ("robot/pose", "plan", "scan"))}
    assert {m.header.frame_id for topic, m in messages if topic.endswith("/scan")} == {"r1/base_link", "r2/base_link"}
    last = {topic: m for topic, m in messages if topic.endswith("/robot/pose")}
    for part in result.robots:  # the log's last pose of each robot: back at its dock
        home = start_pose(resumed.fleet.site, resumed.fleet.grid, building.space(
            held["plan"]["docks"][int(part.robot[1:]) - 1]))
        pose = last[f"/{part.robot}/robot/pose"].pose.position
        assert math.dist((pose.x, pose.y), home.xy) < 1.0


@pytest.mark.parametrize(("flags", "message"), [
    (["--robots", "2", "--resume"], "--resume: the site state holds no survey cut short"),
    (["--robots", "2", "--robot-profile", "r3=legged"],
     "--robot-profile 'r3=legged': there is no robot 'r3'; the robots are r1, r2"),
    (["--robots", "11"], "a survey is split across 1 to 10 robots, got 11"),
])
def test_a_survey_of_several_robots_refuses_what_it_cannot_do_in_one_line(demo_path, tmp_path, capsys, flags, message):
    code = main(["survey", str(demo_path), *flags, "--state", str(tmp_path / "s.db")])
    assert code == 2
    assert capsys.readouterr().err == f"bimnav: error: {message}\n"


@pytest.mark.parametrize(("robots", "message"), [
    ([], "--resume: the survey cut short in the site state was split across 2 robots: resume it with --robots 2"),
    (["--robots", "3"], "--resume: the survey cut short in the site state was split across 2 robots: resume it "
                        "with --robots 2"),
])
def test_a_split_survey_cut_short_is_resumed_only_by_as_many_robots(demo_path, tmp_path, capsys, robots, message):
    state = tmp_path / "s.db"
    store = SiteStore(state)
    try:
        store.record_survey_progress({"rooms": [], "coverage": 0.9, "dock": "", "robots": ["r1", "r2"], "docks": [],
                                      "parts": {}, "unreachable": {}}, 0.0, {})
    finally:
        store.close()
    code = main(["survey", str(demo_path), "--resume", *robots, "--state", str(state)])
    assert code == 2
    assert capsys.readouterr().err == f"bimnav: error: {message}\n"
