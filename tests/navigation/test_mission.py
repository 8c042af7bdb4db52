"""Missions in the digital twin: the demo building, a real model, stop, crash and logs."""

from __future__ import annotations

import math
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from bimnav.app.services.simulate import SimulationRequest, simulate
from bimnav.geometry import Pose2D
from bimnav.navigation import (
    GroundTruthPose,
    MissionConfig,
    MissionRuntime,
    MissionState,
    RecoveryPolicy,
    Site,
    SiteStore,
)
from bimnav.sim import Box, Simulator, build_world
from conftest import bimnav_cli


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))  # ten seeds, a test each (many more missions: `bimnav experiment missions`)
def test_ten_seeds_from_corridor_ouest_to_corridor_est_all_succeed_steered_by_the_bridge(demo_building, seed):
    report, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST", seed=seed,
                                                          localization="bridge"))
    assert report.outcome == "SUCCEEDED" and report.collisions == 0
    assert report.rooms_visited[0] == "CORRIDOR OUEST" and report.rooms_visited[-1] == "CORRIDOR EST"


@pytest.mark.slow
def test_semantic_mode_keeps_out_of_the_hazard_and_basic_mode_crosses_it(demo_building):
    plain, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST"))
    hazard = plain.rooms_visited[1]  # the room the shortest route passes through
    for seed in (1, 2):
        semantic, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST", hazards=(hazard,),
                                                               seed=seed))
        basic, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST", mode="basic",
                                                            hazards=(hazard,), seed=seed))
        assert semantic.outcome == basic.outcome == "SUCCEEDED"
        assert semantic.hazard_crossings == 0 and hazard not in semantic.rooms_visited
        assert basic.hazard_crossings >= 1 and hazard in basic.rooms_visited  # the paper's Fig. 11
        assert semantic.collisions == basic.collisions == 0


def test_a_mission_between_far_apart_rooms_of_office_a_succeeds(load_real):
    building = load_real("Office_A_20110811.ifc")
    planner = Site(building).planner
    from bimnav.semantic import shortest_b_tree

    start = max(planner.map.graph.nodes, key=lambda v: len(planner.map.graph.out_edges(v)))
    reach, _ = shortest_b_tree(planner.map.graph, start)
    goal = max(reach, key=reach.get)
    report, twin = simulate(building, SimulationRequest(start, goal, seed=3))
    assert report.outcome == "SUCCEEDED", report.reason
    assert report.collisions == 0 and len(twin.runtime.route.rooms) >= 4
    assert report.distance_m > 20


def _demo_runtime(demo_building, *, boxes=(), hazards=(), seed=0, config=MissionConfig()):
    site = Site(demo_building)
    for h in hazards:
        site.set_hazard(h)
    grid = site.grid()
    world = build_world(demo_building, grid, boxes=boxes)
    sim = Simulator(world, Pose2D(2.0, 12.0, 0.0), seed=seed)
    return sim, MissionRuntime(site, grid, sim, GroundTruthPose(sim), config=config)


def test_stop_halts_the_robot_within_one_control_period_and_its_braking_distance(demo_building):
    sim, runtime = _demo_runtime(demo_building)
    runtime.move("CORRIDOR EST")
    while sim.speed_mps < 0.6:
        runtime.tick()
        sim.advance(runtime.dt_s)
    speed = sim.speed_mps
    at_stop = sim.true_pose()
    runtime.stop()
    for _ in range(200):
        runtime.tick()
        sim.advance(runtime.dt_s)
        if sim.speed_mps == 0.0:
            break
    travelled = math.dist(at_stop.xy, sim.true_pose().xy)
    allowed = speed * runtime.dt_s + speed ** 2 / (2 * sim.robot.max_accel_mps2) + 0.02
    assert runtime.state is MissionState.CANCELED
    assert sim.speed_mps == 0.0 and travelled <= allowed


def test_a_robot_that_stays_lost_gives_up_in_place_with_a_reason(demo_building):
    policy = RecoveryPolicy().changed("lost", give_up_s=5.0)
    sim, runtime = _demo_runtime(demo_building, config=MissionConfig(recovery=policy))

    class LostAfterAWhile(GroundTruthPose):  # a localizer that loses the robot 3 s in, for good
        @property
        def lost(self):
            return sim.time_s > 3.0

    runtime.poses = LostAfterAWhile(sim)
    runtime.move("CORRIDOR EST")
    at = {}
    report = runtime.run(max_time_s=60, on_tick=lambda rt: at.setdefault("lost", sim.true_pose()) if sim.time_s > 3.0
                         else None)
    assert report.outcome == "FAILED" and "localization lost for 5 s" in report.reason
    assert 8.0 <= report.sim_time_s <= 9.0
    # it braked and turned on the spot; it did not go on along the route
    assert math.dist(at["lost"].xy, sim.true_pose().xy) < 0.3 and sim.speed_mps == 0.0
    assert abs(math.remainder(sim.true_pose().yaw_rad - at["lost"].yaw_rad, math.tau)) > 0.5


@pytest.mark.slow  # a whole mission
def test_an_obstacle_the_bim_lacks_is_passed_around(demo_building):
    hall = demo_building.space("HALL CENTRAL").id
    box = Box("pallet", (17.0, 22.5), (1.2, 1.2), 1.0)  # in the middle of CORRIDOR NORD, on the route
    sim, runtime = _demo_runtime(demo_building, boxes=[box], hazards=[hall])
    runtime.move("CORRIDOR EST")
    report = runtime.run(max_time_s=400)
    assert report.outcome == "SUCCEEDED", report.reason
    assert sim.collisions == 0 and report.replans >= 1


def test_the_robot_stops_at_a_wall_and_never_enters_it(demo_building):
    sim, _ = _demo_runtime(demo_building)
    grid_occupied = sim.world.cells != 0
    sim.send_velocity(1.0, 0.0)  # straight west into the facade at x = 0
    sim.state.yaw = math.pi
    for _ in range(100):
        sim.advance(0.05)
        pose = sim.true_pose()
        assert not grid_occupied[sim.world.grid.frame.to_cell(pose.x_m, pose.y_m)]
    assert sim.collisions == 1 and sim.true_pose().x_m > 0.15


@pytest.mark.slow  # a whole mission
def test_the_simulator_is_deterministic_under_a_seed(demo_building):
    a, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "BUREAU 201", seed=7))
    b, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "BUREAU 201", seed=7))
    assert a.to_dict() | {"wall_time_s": 0} == b.to_dict() | {"wall_time_s": 0}
    other, _ = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "BUREAU 201", seed=8))
    assert other.explored_area_m2 != a.explored_area_m2  # another seed, other sensor noise


def test_rooms_are_marked_scanned_as_the_lidar_covers_them(demo_building):
    report, twin = simulate(demo_building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR EST"))
    scanned = twin.site.conditions.last_scanned_s
    labels = {demo_building.space(s).label for s in scanned}
    assert {"CORRIDOR OUEST", "CORRIDOR EST"} <= labels
    assert "BUREAU 203" not in labels  # behind closed walls: never in sight
    assert 300 < report.explored_area_m2 < 900


@pytest.mark.slow  # a whole mission
def test_site_state_survives_a_sigkill_mid_mission(demo_ifc, tmp_path):
    state = tmp_path / "site.db"
    process = subprocess.Popen(
        [sys.executable, "-m", "bimnav", "simulate", str(demo_ifc), "--from", "CORRIDOR OUEST", "--to",
         "CORRIDOR EST", "--hazard", "BUREAU 204", "--realtime", "--state", str(state), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        seen = {}
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and len(seen) < 2:
            time.sleep(0.5)
            if state.exists():
                try:
                    with sqlite3.connect(state, timeout=1) as db:
                        seen = dict(db.execute("SELECT space_id, last_scanned_s FROM scans"))
                except sqlite3.OperationalError:
                    continue
        assert len(seen) >= 2, "the mission wrote no scans"
        assert process.poll() is None, "the mission ended before it could be killed"
    finally:
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
    assert process.returncode == -signal.SIGKILL
    store = SiteStore(state)
    conditions = store.conditions()
    assert {_id for _id in conditions.hazards} and len(conditions.hazards) == 1
    for space_id, when in seen.items():
        assert conditions.last_scanned_s[space_id] >= when


@pytest.mark.slow  # a whole mission
def test_the_mcap_log_reads_back_with_its_four_topics(demo_ifc, tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    log = tmp_path / "run.mcap"
    out = bimnav_cli("simulate", demo_ifc, "--from", "B-100", "--to", "B-102", "--log", log, "--json")
    assert out.returncode == 0, out.stderr
    with log.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert schemas == {"/robot/pose": "geometry_msgs/PoseStamped", "/plan": "nav_msgs/Path",
                           "/scan": "sensor_msgs/LaserScan", "/map": "nav_msgs/OccupancyGrid"}
        counts = {}
        last = {}
        for _, channel, _, message in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            last[channel.topic] = message
    assert counts["/robot/pose"] > 100 and counts["/scan"] > 50 and counts["/map"] == 1
    grid = last["/map"]
    assert len(grid.data) == grid.info.width * grid.info.height
    assert len(last["/scan"].ranges) == 360


def test_simulate_reports_bad_requests_in_one_line(demo_ifc):
    out = bimnav_cli("simulate", demo_ifc, "--from", "Nowhere", "--to", "B-101")
    assert out.returncode == 2 and "no room called 'Nowhere'" in out.stderr and "Traceback" not in out.stderr


def test_site_store_keeps_what_it_is_told(tmp_path):
    from bimnav.semantic import DEFAULT_PROFILE

    store = SiteStore(tmp_path / "s.db")
    store.set_hazard("A")
    store.set_door_closed("D")
    store.mark_scanned("R", 10.0)
    store.mark_scanned("R", 5.0)  # an older scan does not overwrite a newer one
    store.set_profile(DEFAULT_PROFILE.with_weight("door", 0.7))
    store.record_asset("A1", 1.0, 2.0, 0.5, space_id="R")
    store.close()
    again = SiteStore(tmp_path / "s.db")
    conditions = again.conditions()
    assert conditions.hazards == {"A"} and conditions.closed_doors == {"D"}
    assert conditions.last_scanned_s == {"R": 10.0}
    assert again.profile().door == 0.7
    assert again.assets()[0]["x"] == 1.0
    (tmp_path / "junk.db").write_bytes(b"not a database at all" * 100)
    with pytest.raises(Exception, match="not a bimnav site state file"):
        SiteStore(tmp_path / "junk.db")


def test_progress_names_the_room_and_the_next_door(demo_building):
    sim, runtime = _demo_runtime(demo_building)
    runtime.move("CORRIDOR EST")
    runtime.tick()
    progress = runtime.progress()
    assert progress["state"] == "MOVING" and progress["room"] == "CORRIDOR OUEST"
    assert progress["next_door"] == runtime.route.door_labels[0]
    assert progress["remaining_m"] > 20


class Recorder:
    def __init__(self):
        self.seen: list[tuple] = []
        self.settled: list[float] = []

    def observe(self, pose, scan, now_s):
        self.seen.append((pose, None if scan is None else scan.time_s, now_s))

    def settle(self, now_s):
        self.settled.append(now_s)


@pytest.mark.parametrize("offset_s", [0.0, 100.0])
def test_an_attached_observer_gets_each_tick_s_pose_and_each_new_sweep_once_until_detached(offset_s):
    from small_buildings import two_rooms

    site = Site(two_rooms())
    grid = site.grid("L0")
    sim = Simulator(build_world(site.building, grid), Pose2D(1.0, 2.0, 0.0), robot=site.robot)
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim), clock_offset_s=offset_s)
    recorder = Recorder()
    detach = runtime.attach(recorder)
    runtime.move("East", mode="basic")
    truth, sweeps = [], []
    for _ in range(30):
        truth.append((sim.true_pose(), sim.time_s + offset_s))
        runtime.tick()
        scan = sim.scan()
        sweeps.append(scan.time_s if scan is not None and scan.time_s not in sweeps else None)
        sim.advance(runtime.dt_s)
    assert [(pose, now) for pose, _, now in recorder.seen] == truth
    assert [t for _, t, _ in recorder.seen] == sweeps and sum(t is not None for t in sweeps) >= 2
    runtime.settle_findings()
    assert recorder.settled == [sim.time_s + offset_s]
    detach()
    runtime.tick()
    assert len(recorder.seen) == 30
    with pytest.raises(AttributeError):
        runtime.state = MissionState.SUCCEEDED  # only its own transitions change the mission's state


def test_the_runtime_is_paused_resumed_and_canceled_through_its_commands_saying_why():
    from small_buildings import two_rooms

    site = Site(two_rooms())
    grid = site.grid("L0")
    sim = Simulator(build_world(site.building, grid), Pose2D(1.0, 2.0, 0.0), robot=site.robot)
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim))
    assert not runtime.cancel() and runtime.state == MissionState.IDLE  # nothing going on: a Stop for the next tick
    runtime.move("East", mode="basic")
    runtime.tick()
    runtime.pause("paused: the robot is silent")
    assert (runtime.state, runtime.reason) == (MissionState.PAUSED, "paused: the robot is silent")
    runtime.explain("paused: the robot speaks again; Move to go on")
    runtime.resume("")
    assert (runtime.state, runtime.reason) == (MissionState.MOVING, "")
    assert runtime.cancel() and (runtime.state, runtime.reason) == (MissionState.CANCELED, "stopped by the operator")
    runtime.pause()  # an ended mission is neither paused nor resumed
    runtime.resume()
    assert runtime.state == MissionState.CANCELED and not runtime.cancel()
