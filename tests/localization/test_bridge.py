"""The BIM-aware bridge in the digital twin: dead reckoning along the demo building's glass curtain wall
and back out of it, the jump gate, the look along the planned path for glass, kidnappings, and missions
steered on its estimate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from drives import START, drive_on_truth

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizationMode, LocalizedPose
from bimnav.localization.bridge import DEAD_RECKONING_DRIFT, JUMP_CHI2
from bimnav.navigation import MissionRuntime, Site
from bimnav.sim import Simulator, build_world, demo_world


def test_the_modes_are_one_enum_whose_values_callers_pass_as_strings(demo_building):
    grid = build_occupancy_grid(demo_building)
    assert [m.value for m in LocalizationMode] == ["pf", "naive", "bridge"]
    for value in ("pf", "naive", "bridge"):
        assert LocalizedPose(grid, START, mode=value).mode is LocalizationMode(value)
    assert LocalizedPose(grid, START).mode is LocalizationMode.BRIDGE
    with pytest.raises(ValueError, match="mode must be 'pf', 'naive' or 'bridge', got 'amcl'"):
        LocalizedPose(grid, START, mode="amcl")


def test_dead_reckoning_holds_exactly_while_in_the_glass_zone_and_ends_with_the_drift_said(demo_building):
    """East along CORRIDOR SUD's curtain wall (glass out to x ≈ 31.6 m at y = 1.5 m) into CORRIDOR EST:
    dead reckoning wherever the estimate stands in a glass cell, not once it has left; on leaving, the
    EKF's position variance grows by the drift of the distance driven on dead reckoning."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(27.0, 1.5, 0.0)
    sim = Simulator(build_world(demo_building, grid), start, seed=0)
    pose = LocalizedPose(grid, start, mode="bridge", seed=0)
    sim.send_velocity(0.5, 0.0)
    states, glass_at, grown = [], [], []
    for _ in range(300):  # 15 s, 7.5 m
        before = pose.ekf.covariance[0, 0]
        driven = pose._dr_distance
        was = pose.dead_reckoning
        sim.advance(0.05)
        pose.update(sim)
        cell = grid.frame.to_cell(*pose.ekf.pose().xy)
        states.append(pose.dead_reckoning)
        glass_at.append(bool(grid.glass_zone[cell]))
        if was and not pose.dead_reckoning:
            grown.append((pose.ekf.covariance[0, 0] - before, driven))
    truth_x = sim.true_pose().x_m
    assert truth_x > 33.0
    assert states[0] and not states[-1]
    # the switch follows the glass layer at the estimate (a scan late at most: the switch is made on a scan)
    disagree = sum(s != g for s, g in zip(states, glass_at))
    assert disagree <= 2, disagree
    assert len(grown) == 1  # out once, and never back in
    growth, driven = grown[0]
    assert driven > 2.0
    assert growth >= (DEAD_RECKONING_DRIFT * driven + 0.05) ** 2 * 0.9  # some of it fused away in the same update


@pytest.mark.parametrize("seed", range(3))
def test_the_jump_gate_refuses_a_filter_pose_far_off_and_the_naive_ekf_takes_it(demo_building, seed):
    """Driving north along CORRIDOR OUEST with the filter seeded 1.5 m ahead of the robot, its cloud
    tight: the bridge counts jumps and keeps the EKF on odometry; the naive EKF, fusing every filter
    pose, is pulled towards the wrong place."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 8.0, math.pi / 2)
    ahead = Pose2D(2.0, 9.5, math.pi / 2)
    errors = {}
    for mode in ("bridge", "naive"):
        sim = Simulator(build_world(demo_building, grid), start, seed=seed)
        pose = LocalizedPose(grid, start, mode=mode, seed=seed)
        pose.pf.initialize(ahead, std_xy_m=0.02, std_yaw_rad=0.01)
        _, _, d2 = pose.ekf.innovation(*pose.pf.estimate())
        assert d2 > JUMP_CHI2  # what the gate is there for
        sim.send_velocity(0.5, 0.0)
        for _ in range(40):  # 2 s, 1 m: some four filter updates
            sim.advance(0.05)
            pose.update(sim)
        assert pose.pf.updates >= 2
        errors[mode] = (math.dist(pose.ekf.pose().xy, sim.true_pose().xy), pose.jumps)
    assert errors["bridge"][0] < 0.05 and errors["bridge"][1] >= 2, errors
    assert errors["naive"][0] > 0.1 and errors["naive"][1] == 0, errors


def test_filter_poses_near_the_ekf_pass_the_gate(demo_building):
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(2.0, 8.0, math.pi / 2)
    sim = Simulator(build_world(demo_building, grid), start, seed=1)
    pose = LocalizedPose(grid, start, mode="bridge", seed=1)
    sim.send_velocity(0.5, 0.0)
    for _ in range(40):
        sim.advance(0.05)
        pose.update(sim)
    assert pose.jumps == 0 and pose.pf.updates >= 2 and not pose.dead_reckoning
    assert math.dist(pose.pose().xy, sim.true_pose().xy) < 0.1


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

    sim = drive_on_truth(demo_building, seed, pose, kidnap)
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


@pytest.mark.slow
@pytest.mark.parametrize("start, goal, mode", [("216", "S202", "semantic"), ("S202", "S-6 STORAGE", "semantic"),
                                               ("216", "201", "basic")])
def test_the_bridge_keeps_the_robot_on_office_a_s_long_corridors_and_open_offices(load_real, start, goal, mode):
    """Office_A: out of a small room into the open office every beam's likelihood falls at
    once (AMCL's w_fast/w_slow below 0.6), which read as a kidnapping and lost the robot; along a 20 m
    corridor the filter's cloud jumped to a look-alike place 5 m away and never came back; in basic
    mode from TEAM RM to the CORRIDOR (the issue's mission) the cloud's random recovery particles won
    27 m away. The bridge now asks the map whether the scan fits, from the filter's pose and from the
    EKF's, before calling the robot lost, and seeds a filter that jumped again around the EKF: the
    missions succeed with the estimate within 0.3 m of the truth."""
    from bimnav.app.services.simulate import SimulationRequest, simulate

    building = load_real("Office_A_20110811.ifc")
    for seed in (0, 1):
        report, twin = simulate(building, SimulationRequest(start, goal, mode=mode, seed=seed))
        assert report.outcome == "SUCCEEDED", (seed, report.reason)
        assert report.collisions == 0
        assert twin.runtime.poses.kidnaps == 0
        assert math.dist(twin.simulator.true_pose().xy, twin.runtime.poses.pose().xy) < 0.3


def _walked(grid, points, x, y, lookahead_m):
    """The glass ahead, point by point: from the path's point nearest (x, y), every fourth point within
    ``lookahead_m`` along the path."""
    frame = grid.frame
    gaps = np.linalg.norm(points - [x, y], axis=1)
    start = int(np.argmin(gaps))
    steps = np.linalg.norm(np.diff(points[start:], axis=0), axis=1)
    reach = points[start: start + 1 + int(np.searchsorted(np.cumsum(steps), lookahead_m))]
    cells = [frame.to_cell(px, py) for px, py in reach[::4]]
    return any(frame.contains(c) and grid.glass_zone[c] for c in cells)


def test_the_glass_ahead_is_the_point_by_point_walk_s(demo_building):
    grid = build_occupancy_grid(demo_building)
    assert grid.glass_zone.any()
    rng = np.random.default_rng(7)
    x0, y0, x1, y1 = grid.frame.bounds
    pose = LocalizedPose(grid, Pose2D(5.0, 12.0, 0.0), mode="bridge", seed=0)
    answers = []
    for _ in range(300):
        # a wandering path of 0.05 m steps, some of it outside the grid
        start = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1])
        turns = np.cumsum(rng.normal(0, 0.2, int(rng.integers(1, 400))))
        points = start + np.cumsum(0.05 * np.column_stack([np.cos(turns), np.sin(turns)]), axis=0)
        pose.set_path(points)
        x, y = points[int(rng.integers(len(points)))] + rng.normal(0, 0.5, 2)
        lookahead = float(rng.uniform(0.2, 5.0))
        pose.lookahead_m = lookahead
        pose.ekf.state[:2] = (x, y)  # the robot's estimate, off the path
        cell = grid.frame.to_cell(x, y)
        in_glass = grid.frame.contains(cell) and bool(grid.glass_zone[cell])
        walked = _walked(grid, points, x, y, lookahead)
        assert pose._lidar_distrusted() == (in_glass or walked)
        answers.append(walked)
    assert 20 < sum(answers) < 280  # both answers, many times
    pose.set_path(np.zeros((0, 2)))
    assert pose._path_ahead is None
