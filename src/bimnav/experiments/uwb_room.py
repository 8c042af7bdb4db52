"""Paper Table 1's survey of the test room: the robot laps SALLE D'ESSAI, hears its four beacons on the
simulator's radio and locates them (:func:`survey_test_room`); what it heard, located again
(:func:`locate_test_room`), also serves the radio model's sweep (:mod:`.uwb_sweep`)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
from shapely.geometry import Point

from bimnav.building import Building
from bimnav.experiments import paper
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import ControllerConfig, PurePursuit
from bimnav.sim import Simulator, demo_world
from bimnav.sim.radio import radio_paths
from bimnav.uwb import calibrate_bias, ellipse, locate

_PAPER = paper.section("uwb")
LOOP = [(float(x), float(y)) for x, y in _PAPER["loop"]]  # in SALLE D'ESSAI, clear of boxes and beacons
PAPER_TABLE_1 = _PAPER["table_1"]
CALIBRATION_BEACON = _PAPER["calibration_beacon"]
DETECTIONS = _PAPER["detections"]


def loop_path(laps: int, step_m: float = 0.05) -> np.ndarray:
    corners = LOOP * laps + [LOOP[0]]
    points = []
    for (x0, y0), (x1, y1) in zip(corners, corners[1:]):
        n = max(1, int(math.dist((x0, y0), (x1, y1)) / step_m))
        points += [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n)]
    return np.array(points + [corners[-1]])


def survey_test_room(building: Building, *, seed: int = 0, detections: int = DETECTIONS,
                     calibration_beacon: str = CALIBRATION_BEACON, speed_mps: float = 0.5, min_step_m: float = 0.25,
                     localization: str = "bridge", trace: list | None = None) -> dict:
    """Lap the test room until every beacon has ``detections`` windows; locate the beacons.

    Window positions are ``min_step_m`` apart (the paper's minimum is 10 cm): at 25 cm a window of 70
    spans a whole lap of this small room, so every window sees each beacon from all round. The robot
    steers on, and the windows use, its own pose estimate (``localization``, a
    :class:`~bimnav.localization.LocalizedPose` mode), or ``"truth"``. ``trace``: a list to which each
    radio sweep's geometry is added (:func:`radio_geometry`), for the sensitivity sweep to hear again.
    """
    grid = build_occupancy_grid(building)
    world = demo_world(building, grid, walker=False)
    start = LOOP[0]
    simulator = Simulator(world, Pose2D(start[0], start[1], 0.0), seed=seed)
    perimeter = sum(math.dist(a, b) for a, b in zip(LOOP, LOOP[1:] + LOOP[:1]))
    laps = 1 + int(math.ceil(detections * 70 * min_step_m / perimeter * 1.4))  # spikes and dropouts cost samples
    controller = PurePursuit(loop_path(laps), ControllerConfig(max_speed_mps=speed_mps, goal_tolerance_m=0.3))
    poses = None if localization == "truth" else LocalizedPose(grid, simulator.true_pose(), mode=localization,
                                                                 seed=seed)
    samples: dict[str, list[tuple[float, float, float, float]]] = {b.id: [] for b in world.beacons}
    errors = []
    dt = 0.05
    tag_z = simulator.robot.uwb_tag_height_m
    while controller.remaining_m > 0.3 and simulator.time_s < 3600:  # the loop ends where it starts
        if poses is not None:
            poses.update(simulator)
        pose = simulator.true_pose() if poses is None else poses.pose()
        errors.append(math.dist(pose.xy, simulator.true_pose().xy))
        # each range is paired with the pose of its own instant (the message's own tag position is the
        # simulator's truth, which only scores)
        ranges = simulator.uwb_ranges()
        for r in ranges:
            samples[r.beacon_id].append((pose.x_m, pose.y_m, tag_z, r.range_m))
        if trace is not None and ranges:
            trace += radio_geometry(world, pose, ranges[0])
        v, w = controller.command(pose)
        simulator.send_velocity(v, w)
        simulator.advance(dt)
    truth = {b.id: b.position_m for b in world.beacons}
    located = locate_test_room(building, {k: np.array(v) for k, v in samples.items()}, truth,
                               calibration_beacon=calibration_beacon, detections=detections, min_step_m=min_step_m)
    return {"seed": seed, "localization": localization, "pose_rmse_m": float(np.sqrt(np.mean(np.square(errors)))),
            "sim_time_s": simulator.time_s, **located}


def locate_test_room(building: Building, arrays: dict[str, np.ndarray], truth: dict, *,
                     calibration_beacon: str = CALIBRATION_BEACON, detections: int = DETECTIONS,
                     min_step_m: float = 0.25) -> dict:
    """The test-room survey's beacons from what was heard (per beacon, N×4: the tag's x, y, z and the
    range): the tag's bias calibrated on ``calibration_beacon`` at its known position, the others
    located, each scored on its first ``detections`` windows."""
    # uwb-calibrate's way, on each beacon at its known position: the active surveys take the tag's bias
    # from one of these, never the simulator's
    calibration = {k: calibrate_bias(v[:, :3], v[:, 3], np.tile(truth[k], (len(v), 1))) for k, v in arrays.items()}
    bias = calibration[calibration_beacon]
    results: list[dict] = []
    rejected: Counter = Counter()
    for beacon_id, data in arrays.items():
        if beacon_id == calibration_beacon:
            continue
        found = locate(beacon_id, data[:, :3], data[:, 3], anchor_z=truth[beacon_id][2], bias_m=bias,
                       rejected=rejected, min_step_m=min_step_m) if len(data) else None
        if found is None or not found.windows:  # no window held (the robust fit alone placed it, if at all)
            results.append({"id": beacon_id, "found": False, "fit_error_m": None if found is None else
                            float(math.dist((found.x_m, found.y_m), truth[beacon_id][:2]))})
            continue
        results.append(_beacon_result(building, beacon_id, found.windows[:detections], truth[beacon_id]))
    located = [r for r in results if r["found"]]
    return {
        "calibration_beacon": calibration_beacon, "bias_m": bias, "calibration_m": calibration,
        "beacons": results, "rejected_windows": dict(rejected),
        "mean_error_x_m": float(np.mean([r["error_x_m"]["mean"] for r in located])) if located else None,
        "mean_error_y_m": float(np.mean([r["error_y_m"]["mean"] for r in located])) if located else None,
        "paper": PAPER_TABLE_1,
    }


def radio_geometry(world, pose: Pose2D, heard) -> list[tuple]:
    """One radio sweep's geometry, for :func:`~bimnav.experiments.uwb_sweep.radio_ranges` to hear again
    under another radio model: per beacon (all of them, those the sweep dropped too) its index, the pose
    the survey paired the ranges with (its estimate), the tag's height, the true range from the tag
    (``heard``: one of the sweep's ranges, which carries the tag's true position) and whether the line
    of sight is blocked, as the simulator decides them (:func:`bimnav.sim.radio.radio_paths`)."""
    tag = (heard.tag_x_m, heard.tag_y_m, heard.tag_z_m)
    true_ranges, blocked = radio_paths(world, tag)
    return [(i, pose.x_m, pose.y_m, tag[2], true_range, float(through))
            for i, (true_range, through) in enumerate(zip(true_ranges, blocked))]


def _beacon_result(building: Building, beacon_id: str, windows, truth) -> dict:
    """One beacon's windows against its true position: errors, their mean, the 1-σ ellipse, the room."""
    xs = np.array([w.x_m for w in windows])
    ys = np.array([w.y_m for w in windows])
    ex, ey = np.abs(xs - truth[0]), np.abs(ys - truth[1])
    ed = np.hypot(xs - truth[0], ys - truth[1])
    a, b, angle = ellipse(np.cov(np.vstack([xs, ys])))
    room = next((sp.label for sp in building.spaces
                 if sp.footprint.contains(Point(float(xs.mean()), float(ys.mean())))), None)
    return {
        "id": beacon_id, "found": True, "truth": list(truth), "detections": len(windows),
        "mean_estimate": [float(xs.mean()), float(ys.mean())],
        "error_x_m": {"mean": float(ex.mean()), "min": float(ex.min()), "max": float(ex.max())},
        "error_y_m": {"mean": float(ey.mean()), "min": float(ey.min()), "max": float(ey.max())},
        "error_m": {"mean": float(ed.mean()), "min": float(ed.min()), "max": float(ed.max())},
        "ellipse_1sigma_m": [a, b, angle], "room": room,
        "estimates": [[float(x), float(y)] for x, y in zip(xs, ys)],
    }
