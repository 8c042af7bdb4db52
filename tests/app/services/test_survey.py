"""A whole-floor survey in the twin: out from the dock, every reachable room seen to its target, back."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from bimnav.app.services.survey import SurveyRequest, run_survey
from bimnav.errors import BimnavError, UnknownRoomError
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site, SiteStore


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    return load_building(write_demo_building(tmp_path_factory.mktemp("survey") / "demo.ifc"))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))  # more seeds: `bimnav experiment as-built`
def test_the_demo_floor_is_surveyed_from_the_dock_and_back(demo, seed, tmp_path):
    state = tmp_path / "site.db"
    result = run_survey(demo, SurveyRequest(seed=seed, state=state))
    assert result.outcome == "SUCCEEDED", result.reason
    assert result.collisions == 0
    rooms = {r.label: r for r in result.rooms}
    assert set(rooms) == {s.label for s in demo.spaces}  # none left out
    for room in result.rooms:
        assert room.reached == (room.coverage >= 0.9) and (room.reached or room.reason), room
    assert sum(r.reached for r in result.rooms) >= len(result.rooms) - 1
    # the runtime's own bookkeeping (another count: every cell of the room, its own threshold) agrees:
    # each room seen to 0.9 of its free floor is marked scanned in the site state the survey wrote
    site = Site(demo, store=SiteStore(state))
    try:
        scanned = set(site.conditions.last_scanned_s)
    finally:
        site.close()
    assert {r.id for r in result.rooms if r.reached} <= scanned
    assert result.distance_m > 0 and result.sim_time_s > 0


def test_a_storey_without_a_dock_docks_in_its_first_room(tmp_path):
    from bimnav.app.services.survey import survey_dock

    two = load_building(write_demo_building(tmp_path / "two.ifc", upper_floor=True))
    upper = max(two.storeys, key=lambda s: s.elevation_m)
    dock = survey_dock(two, SurveyRequest(storey=upper.name))
    assert dock.storey == upper.id
    assert survey_dock(two, SurveyRequest()).storey != upper.id  # the model's start room, on the lower floor


def test_a_room_behind_a_closed_door_is_reported_with_the_doors_label(demo):
    room = demo.space("LOCAL TECHNIQUE")
    (door,) = [d for d in demo.doors if room.id in d.spaces]
    result = run_survey(demo, SurveyRequest(rooms=(room.label,), closed_doors=(door.id,)))
    (seen,) = result.rooms
    assert result.outcome == "SUCCEEDED" and not seen.reached  # back at the dock: an unreachable room is no failure
    assert seen.reason == f"{room.label}: behind closed door {door.label}" and door.id not in seen.reason


def test_a_room_of_another_storey_or_unknown_is_refused(demo):
    with pytest.raises(UnknownRoomError):
        run_survey(demo, SurveyRequest(rooms=("NO SUCH ROOM",)))
    with pytest.raises(BimnavError, match="coverage"):
        run_survey(demo, SurveyRequest(coverage=1.5))


@pytest.mark.slow
def test_the_command_surveys_two_rooms_and_ends_at_the_dock(tmp_path):
    path = write_demo_building(tmp_path / "demo.ifc")
    out = subprocess.run([sys.executable, "-m", "bimnav", "survey", str(path), "--rooms", "BUREAU 201", "BUREAU 202",
                          "--state", str(tmp_path / "site.db"), "--json"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert {"outcome", "run", "dock", "distance_m", "sim_time_s", "collisions", "rooms", "new_elements",
            "deviations"} <= set(result)
    assert [r["label"] for r in result["rooms"]] == ["BUREAU 201", "BUREAU 202"]
    assert all(r["reached"] and r["coverage"] >= 0.9 for r in result["rooms"])
    assert "stop 1/" in out.stderr  # progress, on stderr
    assert math.isfinite(result["distance_m"])


def test_the_command_names_a_bad_coverage(tmp_path):
    out = subprocess.run([sys.executable, "-m", "bimnav", "survey", "x.ifc", "--coverage", "2", "--state",
                          str(tmp_path / "s.db")], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2
    assert "--coverage" in out.stderr.strip().splitlines()[-1]


def test_a_model_file_after_the_room_list_is_named_not_taken_for_a_room(tmp_path):
    """``--rooms A B FILE.ifc`` would read FILE.ifc as a room and then miss the model: refused, saying so;
    the same rooms with the file first are read."""
    from bimnav.cli import build_parser

    out = subprocess.run([sys.executable, "-m", "bimnav", "survey", "--rooms", "BUREAU 201", "site.IFC", "--state",
                          str(tmp_path / "s.db")], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 2
    assert "'site.IFC' is a model file, not a room" in out.stderr.strip().splitlines()[-1]
    args = build_parser().parse_args(["survey", "site.ifc", "--rooms", "BUREAU 201", "ifc", "--state", "s.db"])
    assert (args.file.name, args.rooms) == ("site.ifc", ["BUREAU 201", "ifc"])


@pytest.mark.slow
def test_each_run_is_a_record_numbered_in_order_and_never_rewritten(demo, tmp_path):
    state = tmp_path / "site.db"
    first = run_survey(demo, SurveyRequest(rooms=("BUREAU 201",), state=state))
    site = Site(demo, store=SiteStore(state))
    try:
        kept = site.survey_runs()
    finally:
        site.close()
    second = run_survey(demo, SurveyRequest(rooms=("BUREAU 202",), state=state, seed=1))
    assert (first.run, second.run) == (1, 2)
    site = Site(demo, store=SiteStore(state))
    try:
        runs = site.survey_runs()
    finally:
        site.close()
    assert [r["run"] for r in runs] == [1, 2] and runs[0] == kept[0]
    assert [room["label"] for room in runs[1]["record"]["rooms"]] == ["BUREAU 202"]
    assert runs[0]["started_s"] < runs[1]["started_s"] and runs[0]["started_s"] < runs[0]["finished_s"]
    # each run's MCAP log, beside the site state: the robot's poses, plans, scans and the map, stamped in
    # Unix time within the run, as a ROS 2 tool reads it
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    for run in runs:
        by_topic: dict[str, list] = {}
        with open(state.parent / "site-surveys" / run["record"]["log"], "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages():
                by_topic.setdefault(channel.topic, []).append((message.log_time / 1e9, decoded))
        assert {"/robot/pose", "/plan", "/scan", "/map"} <= set(by_topic)
        stamps = [stamp for messages in by_topic.values() for stamp, _ in messages]
        assert run["started_s"] - 0.01 <= min(stamps) and max(stamps) <= run["finished_s"] + 0.01
        header = by_topic["/robot/pose"][-1][1].header
        assert header.frame_id == "map" and abs(header.stamp.sec - run["finished_s"]) < 2


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_office_a_level_1_is_surveyed_and_its_closed_off_rooms_named(seed, tmp_path):
    """A real model: every room of Level 1 the robot can reach is seen to 0.9 of its floor, and each it
    cannot is named with why (the plan's own search; the robot is 0.43 m wide with its margins)."""
    from conftest import shared_ifc

    office = load_building(shared_ifc("Office_A_20110811.ifc"))
    result = run_survey(office, SurveyRequest(storey="Level 1", seed=seed, state=tmp_path / "site.db"))
    assert result.outcome == "SUCCEEDED", result.reason
    assert result.collisions == 0
    level_1 = office.storey("Level 1").id
    assert {r.id for r in result.rooms} == {s.id for s in office.spaces if s.storey == level_1}
    missed = [r for r in result.rooms if not r.reached]
    assert all(r.reason for r in missed) and len(missed) <= 3
    assert all(r.coverage >= 0.9 for r in result.rooms if r.reached)


@pytest.mark.slow
def test_a_survey_killed_halfway_resumes_with_the_rooms_left_only(demo, tmp_path):
    """The survey's process is killed once it has seen three rooms; ``resume`` drives to the rooms not yet
    seen only, and its record names the rooms the cut-short part saw."""
    import signal
    import time

    path = write_demo_building(tmp_path / "demo.ifc")
    state = tmp_path / "site.db"
    process = subprocess.Popen([sys.executable, "-m", "bimnav", "survey", str(path), "--state", str(state)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        held = None
        while process.poll() is None:  # the state the survey writes, read as it goes (a timeout guards the test)
            if state.is_file():
                store = SiteStore(state)
                held = store.survey_progress()
                store.close()
                if held is not None and len(held["done"]) >= 3:
                    break
            time.sleep(0.05)  # a polling interval, not a wait for the survey
        assert process.poll() is None, "the survey ended before it was cut short"
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    finally:
        process.kill()
    store = SiteStore(state)
    held = store.survey_progress()
    assert store.survey_runs() == [] and held is not None
    store.close()
    done = set(held["done"])
    driven: list[str] = []
    result = run_survey(demo, SurveyRequest(state=state, resume=True),
                        progress=lambda stop, stops, label, share: driven.append(label))
    labels = {s.id: s.label for s in demo.spaces}
    assert set(result.resumed) == done and result.run == 1
    assert not {labels[r] for r in done} & set(driven)  # no viewpoint of a room already seen
    assert result.outcome == "SUCCEEDED" and all(r.reached for r in result.rooms if r.id in done)
    with pytest.raises(BimnavError, match="no survey cut short"):
        run_survey(demo, SurveyRequest(state=state, resume=True))


class NoLidar:
    """The simulated robot with its lidar's topic gone quiet: no scan ever comes (as from a robot in Nav2
    mode whose ``scan`` nobody publishes); it drives, senses its obstacles and odometry as before."""

    def __init__(self, robot):
        self.robot = robot

    def scan(self):
        return None

    def __getattr__(self, name):
        return getattr(self.robot, name)


def test_a_robot_that_sends_no_scan_drives_the_survey_and_says_no_room_was_seen(demo):
    from bimnav.app.services.survey import NO_SCAN, SurveyRun
    from bimnav.app.services.twin import digital_twin, start_pose
    from bimnav.navigation import MissionRuntime

    site = Site(demo)
    dock = demo.space("CORRIDOR OUEST")
    twin = digital_twin(site, dock, localization="truth")  # steered on the truth: no scan needed to localize
    runtime = MissionRuntime(site, twin.grid, NoLidar(twin.simulator), twin.runtime.poses)
    survey = SurveyRun(site, runtime, SurveyRequest(rooms=("BUREAU 201",)), start=start_pose(site, twin.grid, dock),
                       score=twin.score)
    result = survey.run()
    assert survey.driver.home and survey.driver.next == len(survey.plan.stops) - 1  # every stop driven to, and back
    assert result.outcome == "INCOMPLETE" and result.reason == NO_SCAN and result.collisions == 0
    (room,) = result.rooms
    assert (room.label, room.coverage, room.reached, room.reason) == ("BUREAU 201", 0.0, False, NO_SCAN)
    assert [r["reason"] for r in survey.status()["rooms"]] == [NO_SCAN]  # as the GUI's progress shows it
    # the same survey with the lidar: seen, and no such reason
    twin = digital_twin(site, dock, localization="truth")
    seeing = SurveyRun(site, twin.runtime, SurveyRequest(rooms=("BUREAU 201",)),
                       start=start_pose(site, twin.grid, dock), score=twin.score)
    assert seeing.run().outcome == "SUCCEEDED" and not seeing.driver.blind
    assert [r["reason"] for r in seeing.status()["rooms"]] == [""]
