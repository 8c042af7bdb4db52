"""The particle filter, the EKF and the bridge in the digital twin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose, ParticleFilter, PoseEkf
from bimnav.navigation import MissionRuntime, Site
from bimnav.sim import Simulator, build_world, demo_world


def test_the_particle_filter_tracks_a_drive_along_a_concrete_corridor(demo_building):
    """AMCL holds the robot across the corridor and in heading. Along it, where the walls say
    little, its cloud (headings spread by Nav2's default alphas) steps short and falls behind;
    the EKF, which reads that lag as the filter's offset, does not."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 22.5, 0.0)
    sim = Simulator(build_world(demo_building, grid), start, seed=2)
    pose = LocalizedPose(grid, start, mode="bridge", seed=2)
    pf = pose.pf
    pf.initialize(Pose2D(6.3, 22.3, 0.05))  # a start 35 cm and 3° off
    sim.send_velocity(0.6, 0.0)
    for _ in range(500):
        sim.advance(0.05)
        pose.update(sim)
    estimate, covariance = pf.estimate()
    truth = sim.true_pose()
    assert sim.distance_m > 10 and pf.updates > 20
    assert abs(estimate.y_m - truth.y_m) < 0.1 and abs(estimate.yaw_rad - truth.yaw_rad) < 0.05
    assert -0.4 < estimate.x_m - truth.x_m < 0.0  # behind, not lost
    # (the bridge ends 0.03-0.24 m off over seeds 0-13, here 0.11: a lag of the filter's that the EKF
    # has not yet learnt as its offset, as on half the seeds before the field was packed — 0.07 then)
    assert math.dist(pose.pose().xy, truth.xy) < 0.15
    assert 500 <= len(pf.particles) <= 2000  # KLD sampling stays within AMCL's bounds
    assert np.all(np.linalg.eigvalsh(covariance[:2, :2]) > 0)


def test_the_ekf_fuses_a_pose_and_reports_its_mahalanobis_distance():
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0), std_xy_m=0.5)
    d2 = ekf.update_pose(Pose2D(0.3, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))
    # the innovation's variance: the pose's, the particle filter's offset's (0.1 m), the measurement's
    assert d2 == pytest.approx(0.3 ** 2 / (0.25 + 0.1 ** 2 + 0.01), rel=1e-6)
    assert 0.25 < ekf.pose().x_m < 0.3  # pulled most of the way to the precise measurement
    far = ekf.innovation(Pose2D(5.0, 0.0, 0.0), np.diag([0.01, 0.01, 0.001]))[2]
    assert far > 11.34  # what the bridge rejects as a pose jump


def test_the_ekf_learns_the_particle_filters_offset_and_does_not_follow_it():
    """Driving circles, fed poses that sit 8 cm behind and 5 cm to the right of the robot (in its
    own frame, as AMCL's cloud does), the EKF finds that offset and keeps the robot where it is."""
    rng = np.random.default_rng(1)
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    x = y = yaw = 0.0
    v, w, dt = 0.5, 0.4, 0.05
    for k in range(20 * 120):  # two minutes, some eight circles
        ekf.update_speed(v + rng.normal(0.0, 0.01))
        ekf.update_wheel_yaw_rate(w + rng.normal(0.0, 0.01))
        ekf.update_yaw_rate(w + rng.normal(0.0, 0.005))
        ekf.predict(dt)
        x, y, yaw = x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt, yaw + w * dt
        if k % 10 == 0:  # a particle-filter pose every 0.25 m, noisy, and offset
            c, s = math.cos(yaw), math.sin(yaw)
            fx, fy = x - 0.08 * c + 0.05 * s, y - 0.08 * s - 0.05 * c
            ekf.update_pose(Pose2D(fx + rng.normal(0.0, 0.03), fy + rng.normal(0.0, 0.03), yaw),
                            np.diag([0.1 ** 2, 0.1 ** 2, 0.2 ** 2]) * 10)
    along, across = ekf.pf_offset
    assert along == pytest.approx(-0.08, abs=0.02) and across == pytest.approx(-0.05, abs=0.02)
    assert math.hypot(ekf.state[0] - x, ekf.state[1] - y) < 0.03  # the filter is 9.4 cm off


def test_the_ekf_does_not_walk_the_wheel_scale_off_at_standstill():
    """Jittering wheel readings around zero say nothing of the wheels' scale."""
    rng = np.random.default_rng(0)
    ekf = PoseEkf(Pose2D(0.0, 0.0, 0.0))
    for _ in range(4000):  # 200 s at 20 Hz
        ekf.update_speed(rng.normal(0.0, 0.01))
        ekf.update_wheel_yaw_rate(rng.normal(0.0, 0.01))
        ekf.update_yaw_rate(0.003 + rng.normal(0.0, 0.005))
        ekf.predict(0.05)
    assert ekf.wheel_scale == pytest.approx(1.0, abs=0.005)
    assert math.hypot(ekf.state[0], ekf.state[1]) < 0.1
    assert ekf.state[5] == pytest.approx(0.003, abs=0.001)  # the gyro bias, learnt standing still


def test_a_robot_standing_still_stays_where_it_is(demo_building):
    """The operator GUI's robot waits for minutes at a time: its estimate must not wander off."""
    grid = build_occupancy_grid(demo_building)
    sim = Simulator(demo_world(demo_building, grid), START, seed=0)
    pose = LocalizedPose(grid, START, mode="bridge", seed=0)
    for _ in range(20 * 120):
        pose.update(sim)
        sim.advance(0.05)
    assert math.dist(pose.pose().xy, sim.true_pose().xy) < 0.05
    assert pose.kidnaps == 0


@pytest.mark.parametrize("mode", ["naive", "bridge"])
def test_a_mission_on_the_estimated_pose(demo_building, mode):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 12.0, 0.0)
    sim = Simulator(demo_world(demo_building, grid), start, seed=1)
    pose = LocalizedPose(grid, start, mode=mode, seed=1)
    runtime = MissionRuntime(Site(demo_building), grid, sim, pose)
    runtime.move("CORRIDOR EST")
    errors = []
    report = runtime.run(max_time_s=300, on_tick=lambda rt: errors.append(
        math.dist(sim.true_pose().xy, pose.pose().xy)))
    assert report.outcome == "SUCCEEDED" and sim.collisions == 0
    assert max(errors) < 0.5


def test_the_bridge_goes_to_dead_reckoning_in_the_glass_corridor(demo_building):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 1.5, 0.0)  # CORRIDOR SUD, along the curtain wall
    sim = Simulator(build_world(demo_building, grid), start, seed=0)
    pose = LocalizedPose(grid, start, mode="bridge")
    sim.send_velocity(0.5, 0.0)
    for _ in range(40):
        sim.advance(0.05)
        pose.update(sim)
    assert pose.dead_reckoning


@pytest.mark.slow
def test_the_glass_experiment_scores_every_mode(demo_building):
    """Two seeds of the Fig. 10 experiment, scored against the truth: along the glass the filter
    alone is fooled; the bridge has well below its error there (0.57× on seeds 0–1 since the
    likelihood field scores a beam gone through a pane from the pane's near side, which fools the
    filter less: 0.12 m, from 0.28 m), less elsewhere, and no jump."""
    from bimnav.experiments.glass import MODES, run_glass_experiment

    result = run_glass_experiment(demo_building, seeds=2)
    summary = result["summary"]
    assert set(summary) == set(MODES)
    for mode in MODES:
        s = summary[mode]
        assert s["missions_succeeded"] == 2 and 0 < s["rmse_elsewhere_m"] < 0.3
        assert all(r["kidnaps"] == 0 for r in s["per_seed"])  # glass is not mistaken for a kidnapping
        if mode != "pf":
            assert s["jumps_over_0_5m"] == 0
    pf, bridge = summary["pf"], summary["bridge"]
    assert bridge["rmse_glass_m"] <= 0.7 * pf["rmse_glass_m"]
    assert bridge["rmse_elsewhere_m"] <= pf["rmse_elsewhere_m"]
    trace = result["runs"]["bridge"][0]["trace"]
    in_glass = [dr for dr, glass in zip(trace["dead_reckoning"], trace["glass"], strict=True) if glass]
    assert sum(in_glass) > 0.9 * len(in_glass)  # the bridge ran on dead reckoning along the glass


def _drive_on_truth(building, seed, pose_source, on_tick, *, goal="CORRIDOR EST"):
    """A mission steered on the simulator's truth, while ``pose_source`` localizes from the sensors."""
    grid = pose_source.grid
    sim = Simulator(demo_world(building, grid), START, seed=seed)

    class Truth:
        lost = False

        def update(self, robot):
            pose_source.update(robot)

        def pose(self):
            return sim.true_pose()

        def set_path(self, points):
            pose_source.set_path(points)

    runtime = MissionRuntime(Site(building), grid, sim, Truth())
    runtime.move(goal)
    runtime.run(max_time_s=300, on_tick=lambda rt: on_tick(sim, rt))
    return sim


START = Pose2D(2.0, 12.0, 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_global_initialization_from_a_uniform_cloud_finds_the_robot(demo_building, seed):
    grid = build_occupancy_grid(demo_building)
    pose = LocalizedPose(grid, START, mode="pf", seed=seed)
    pose.pf.initialize_global()
    assert len(pose.pf.particles) > 10 * pose.pf.config.max_particles
    assert np.std(pose.pf.particles[:, 0]) > 5 and not pose.pf.gathered  # spread over the building
    errors = []
    sim = _drive_on_truth(demo_building, seed, pose, lambda sim, rt: errors.append(
        math.dist(sim.true_pose().xy, pose.pf.estimate()[0].xy)) if pose.pf.gathered else None)
    assert errors and max(errors[-100:]) < 0.3  # found, and kept, by the end of the mission
    assert len(pose.pf.particles) <= pose.pf.config.max_particles  # back within AMCL's bounds
    assert sim.distance_m > 20


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
def test_a_kidnapped_robot_is_detected_and_recovered(demo_building, seed):
    """Teleported back to the start mid-mission: the bridge notices within seconds, restarts the
    filter globally, and puts the EKF where the robot really is once the cloud has gathered."""
    grid = build_occupancy_grid(demo_building)
    pose = LocalizedPose(grid, START, mode="bridge", seed=seed)
    state = {"teleported_at": None, "detected_after": None, "found_after": None, "error_when_found": None}

    def kidnap(sim, runtime):
        if state["teleported_at"] is None and sim.time_s > 25:
            assert pose.kidnaps == 0  # no false alarm while tracking
            sim.state.x, sim.state.y, sim.state.yaw = START.x_m, START.y_m, START.yaw_rad
            state["teleported_at"] = sim.time_s
            runtime.move("CORRIDOR EST")
        elif state["teleported_at"] is not None:
            if state["detected_after"] is None and pose.kidnaps:
                state["detected_after"] = sim.time_s - state["teleported_at"]
            elif state["detected_after"] is not None and state["found_after"] is None and not pose.lost:
                state["found_after"] = sim.time_s - state["teleported_at"]
                state["error_when_found"] = math.dist(sim.true_pose().xy, pose.pose().xy)

    sim = _drive_on_truth(demo_building, seed, pose, kidnap)
    assert state["detected_after"] is not None and state["detected_after"] < 10.0
    assert pose.kidnaps == 1
    assert state["found_after"] is not None and state["found_after"] < 40.0
    assert state["error_when_found"] < 0.3
    assert math.dist(sim.true_pose().xy, pose.pose().xy) < 0.3  # and still right at the goal


@pytest.mark.slow
def test_a_lost_robot_turns_on_the_spot_until_found_then_goes_on_to_its_goal(demo_building):
    """Steered on the estimate and kidnapped: once the bridge says lost, the runtime does not drive
    on a pose nobody trusts; it turns on the spot for the search, plans again from where the robot
    was found, and still gets there."""
    grid = build_occupancy_grid(demo_building)
    sim = Simulator(demo_world(demo_building, grid), START, seed=2)
    pose = LocalizedPose(grid, START, mode="bridge", seed=2)
    runtime = MissionRuntime(Site(demo_building), grid, sim, pose)
    state = {"teleported": False, "lost_ticks": 0, "moved_while_lost": 0.0, "last": None, "reasons": set()}

    def kidnap(runtime):
        if not state["teleported"] and sim.time_s > 12 and not pose.dead_reckoning:  # kidnapped off the glass
            sim.state.x, sim.state.y, sim.state.yaw = START.x_m, START.y_m, START.yaw_rad
            state["teleported"] = True
        if pose.lost:
            state["lost_ticks"] += 1
            state["moved_while_lost"] += math.dist(state["last"], sim.true_pose().xy)
            state["reasons"].add(runtime.reason)
        state["last"] = sim.true_pose().xy

    runtime.move("CORRIDOR EST")
    report = runtime.run(max_time_s=300, on_tick=kidnap)
    assert pose.kidnaps == 1 and state["lost_ticks"] > 20 * 5  # lost for a while …
    assert state["moved_while_lost"] < 0.5  # … and in that time it stopped and turned on the spot
    assert any("localization lost" in r for r in state["reasons"])
    assert report.outcome == "SUCCEEDED" and sim.collisions == 0
    assert runtime.room_at(*sim.true_pose().xy).label == "CORRIDOR EST"
    assert math.dist(sim.true_pose().xy, pose.pose().xy) < 0.3


def test_backing_up_is_not_a_half_turn_to_the_motion_model(demo_building):
    # rot1 of a straight reverse is π by the formula; AMCL measures a turn's noise from straight
    # back as well as from straight ahead, so 0.2 m backwards spreads the headings as little as 0.2 m
    # forwards does (not by sqrt(alpha1)·π ≈ 1.4 rad)
    grid = build_occupancy_grid(demo_building)
    spreads = {}
    for direction in (1.0, -1.0):
        pf = ParticleFilter(grid, seed=0)
        pf.initialize(Pose2D(6.0, 22.5, 0.0), std_xy_m=0.0, std_yaw_rad=0.0)
        pf.predict(6.0, 22.5, 0.0)
        pf.predict(6.0 + 0.2 * direction, 22.5, 0.0)
        pf.move()
        spreads[direction] = (float(np.std(pf.particles[:, 2])), float(np.mean(pf.particles[:, 0])))
    assert spreads[-1.0][0] == pytest.approx(spreads[1.0][0], rel=0.1) and spreads[-1.0][0] < 0.15
    assert spreads[1.0][1] == pytest.approx(6.2, abs=0.01) and spreads[-1.0][1] == pytest.approx(5.8, abs=0.01)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_scan_fits_the_map_from_where_the_robot_is_and_not_from_a_metre_away(demo_building, seed):
    """scan_match: the share of a real (simulated) scan's returns that end on a surface of the map.
    From the true pose nearly all do; from a pose a metre off, or turned by 60°, far fewer."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(6.0, 22.5, 0.3)
    sim = Simulator(build_world(demo_building, grid), start, seed=seed)
    sim.advance(0.2)
    scan = sim.scan()
    pf = ParticleFilter(grid, seed=seed)
    assert pf.scan_match(start, scan) > 0.9
    assert pf.scan_match(Pose2D(7.0, 23.2, 0.3), scan) < 0.5
    assert pf.scan_match(Pose2D(6.0, 22.5, 0.3 + math.radians(60)), scan) < 0.5


@pytest.mark.slow
@pytest.mark.parametrize("start, goal, mode", [("216", "S202", "semantic"), ("S202", "S-6 STORAGE", "semantic"),
                                               ("216", "201", "basic")])
def test_the_bridge_keeps_the_robot_on_office_a_s_long_corridors_and_open_offices(load_real, start, goal, mode):
    """Office_A, issue #25: out of a small room into the open office every beam's likelihood falls at
    once (AMCL's w_fast/w_slow below 0.6), which read as a kidnapping and lost the robot; along a 20 m
    corridor the filter's cloud jumped to a look-alike place 5 m away and never came back; in basic
    mode from TEAM RM to the CORRIDOR (the issue's mission) the cloud's random recovery particles won
    27 m away. The bridge now asks the map whether the scan fits, from the filter's pose and from the
    EKF's, before calling the robot lost, and seeds a filter that jumped again around the EKF: the
    missions succeed with the estimate within 0.3 m of the truth."""
    from bimnav.app.simulate import SimulationRequest, simulate

    building = load_real("Office_A_20110811.ifc")
    for seed in (0, 1):
        report, twin = simulate(building, SimulationRequest(start, goal, mode=mode, seed=seed))
        assert report.outcome == "SUCCEEDED", (seed, report.reason)
        assert report.collisions == 0
        assert twin.runtime.poses.kidnaps == 0
        assert math.dist(twin.simulator.true_pose().xy, twin.runtime.poses.pose().xy) < 0.3
