"""Paper Table 1 and Fig. 9, in the digital twin: four beacons on equipment in the test room.

The robot laps the test room (its boxes leave the line of sight to one beacon grazing a box, as
the paper's tag 36 was partly occluded); ranges come from the simulator's radio, whose noise
model follows the real logs in ``shared/uwb`` (5 cm noise, a 0.2 m device bias, NLOS bias and
outliers, dropouts). The device bias is calibrated on one beacon at a known position (A2, in
clear view), the other three are located: 20 detections of 70 positions each. As on the real robot,
the tag's positions are the robot's own estimate (the BIM-aware bridge), which it also steers on;
the simulator's truth only scores — and, for comparison, a second survey on the true poses shows
how much of the error localization adds.
"""

from __future__ import annotations

import math
from collections import Counter
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from shapely.geometry import Point

from bimnav.app.experiments.report import write_section
from bimnav.building import Asset, Building
from bimnav.building import demo as layout
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, ControllerConfig, MissionRuntime, PurePursuit, Site
from bimnav.sim import Simulator, demo_world
from bimnav.uwb import calibrate_bias, ellipse, locate

LOOP = [(5.8, 4.6), (12.4, 4.6), (12.4, 6.7), (5.8, 6.7)]  # in SALLE D'ESSAI, clear of boxes and beacons
PAPER_TABLE_1 = {"mean_error_x_m": 0.119, "mean_error_y_m": 0.115}
PAPER = ("Table 1 (the paper, four beacons, 20 detections each): mean error X 0.119 m (min 0.0116, max "
         "0.489), Y 0.115 m (min 0.0119, max 0.638); the partly occluded tag 36 was the worst. Fig. 9 shows "
         "truth, mean estimates and 1-σ ellipses, as ours does.")


def loop_path(laps: int, step_m: float = 0.05) -> np.ndarray:
    corners = LOOP * laps + [LOOP[0]]
    points = []
    for (x0, y0), (x1, y1) in zip(corners, corners[1:]):
        n = max(1, int(math.dist((x0, y0), (x1, y1)) / step_m))
        points += [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n)]
    return np.array(points + [corners[-1]])


def survey_test_room(building: Building, *, seed: int = 0, detections: int = 20, calibration_beacon: str = "A2",
                     speed_mps: float = 0.5, min_step_m: float = 0.25, localization: str = "bridge") -> dict:
    """Lap the test room until every beacon has ``detections`` windows; locate the beacons.

    Window positions are ``min_step_m`` apart (the paper's minimum is 10 cm): at 25 cm a window of 70
    spans a whole lap of this small room, so every window sees each beacon from all round. The robot
    steers on, and the windows use, its own pose estimate (``localization``, a
    :class:`~bimnav.localization.LocalizedPose` mode), or ``"truth"``.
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
        for r in simulator.uwb_ranges():
            samples[r.beacon_id].append((pose.x_m, pose.y_m, tag_z, r.range_m))
        v, w = controller.command(pose)
        simulator.send_velocity(v, w)
        simulator.advance(dt)
    truth = {b.id: b.position_m for b in world.beacons}
    arrays = {k: np.array(v) for k, v in samples.items()}
    cal = arrays[calibration_beacon]
    bias = calibrate_bias(cal[:, :3], cal[:, 3], np.tile(truth[calibration_beacon], (len(cal), 1)))
    results: list[dict] = []
    rejected: Counter = Counter()
    for beacon_id, data in arrays.items():
        if beacon_id == calibration_beacon:
            continue
        found = locate(beacon_id, data[:, :3], data[:, 3], anchor_z=truth[beacon_id][2], bias_m=bias,
                       rejected=rejected, min_step_m=min_step_m)
        if found is None:
            results.append({"id": beacon_id, "found": False})
            continue
        results.append(_beacon_result(building, beacon_id, found.windows[:detections], truth[beacon_id]))
    located = [r for r in results if r["found"]]
    return {
        "seed": seed, "localization": localization, "pose_rmse_m": float(np.sqrt(np.mean(np.square(errors)))),
        "calibration_beacon": calibration_beacon, "bias_m": bias, "sim_time_s": simulator.time_s,
        "beacons": results, "rejected_windows": dict(rejected),
        "mean_error_x_m": float(np.mean([r["error_x_m"]["mean"] for r in located])) if located else None,
        "mean_error_y_m": float(np.mean([r["error_y_m"]["mean"] for r in located])) if located else None,
        "paper": PAPER_TABLE_1,
    }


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


def survey_beacon(building: Building, beacon_id: str, *, seed: int = 0, site: Site | None = None) -> dict:
    """Beyond the paper: the active survey of one beacon, from CORRIDOR SUD. The robot heads for the
    test room on the bridge's estimate; once the ranges pin the beacon's rough position it drives
    the survey pattern round it, and locates it from what it heard there (single windows, not the
    lapped room's twenty)."""
    site = site or Site(building)
    grid = site.grid()
    world = demo_world(building, grid, walker=False)
    beacon = next(b for b in world.beacons if b.id == beacon_id)
    simulator = Simulator(world, Pose2D(15.0, 1.5, 0.0), seed=seed, robot=site.robot)
    poses = LocalizedPose(grid, simulator.true_pose(), mode="bridge", seed=seed)
    runtime = MissionRuntime(site, grid, simulator, poses)
    survey = BeaconSurvey(runtime, beacon_id, anchor_z=beacon.position_m[2], bias_m=simulator.sensors.uwb_bias_m)
    runtime.move(layout.TEST_ROOM)
    while survey.phase not in ("done", "failed") and simulator.time_s < 400:
        runtime.tick()
        survey.step()
        simulator.advance(runtime.dt_s)
    out = {"id": beacon_id, "seed": seed, "phase": survey.phase, "reason": survey.reason,
           "sim_time_s": round(simulator.time_s, 1), "collisions": simulator.collisions,
           "rough_error_m": None if survey.centre is None else math.dist(survey.centre, beacon.position_m[:2])}
    if survey.result is not None:
        r = survey.result
        out |= {"estimate": [r.x_m, r.y_m], "windows": r.detections,
                "error_m": math.dist((r.x_m, r.y_m), beacon.position_m[:2])}
    return out


def found_assets(building: Building, summary: dict) -> list[Asset]:
    """The located beacons as assets: in the space that holds their estimate."""
    assets = []
    for r in summary["beacons"]:
        if not r["found"]:
            continue
        x, y = r["mean_estimate"]
        space = next((s for s in building.spaces if s.footprint.contains(Point(x, y))), None)
        a, b, _ = r["ellipse_1sigma_m"]
        assets.append(Asset(r["id"], f"Beacon {r['id']}", space.storey if space else None,
                            space.id if space else None, (x, y, r["truth"][2]), (a, b), r["detections"],
                            summary.get("detected_at", "")))
    return assets


def write_uwb_experiment(building: Building, out_dir: Path, *, seed: int = 0) -> dict:
    """``bimnav experiment uwb``: summary.json, a Table-1-style Markdown section, a Fig-9-style plot,
    and a copy of the model with the beacons written back (``with_assets.ifc``)."""
    from bimnav.ifc.assets import write_assets

    out_dir.mkdir(parents=True, exist_ok=True)
    summary = survey_test_room(building, seed=seed)
    on_truth = survey_test_room(building, seed=seed, localization="truth")
    summary["on_true_poses"] = {k: on_truth[k] for k in ("mean_error_x_m", "mean_error_y_m", "bias_m")}
    summary["active_survey"] = [survey_beacon(building, b.id, seed=seed) for b in layout.BEACONS]
    summary["detected_at"] = datetime.now(UTC).isoformat(timespec="seconds")
    write_assets(building.source, out_dir / "with_assets.ifc", found_assets(building, summary))
    _plot_fig9(building, summary, out_dir / "uwb_fig9.png")
    rows = ["| beacon | mean err x (m) | min | max | mean err y (m) | min | max | mean dist (m) | min | max |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in summary["beacons"]:
        if r["found"]:
            ex, ey, ed = r["error_x_m"], r["error_y_m"], r["error_m"]
            rows.append(f"| {r['id']} | {ex['mean']:.3f} | {ex['min']:.3f} | {ex['max']:.3f} | {ey['mean']:.3f} | "
                        f"{ey['min']:.3f} | {ey['max']:.3f} | {ed['mean']:.3f} | {ed['min']:.3f} | {ed['max']:.3f} |")
    write_section(out_dir, "uwb",
        "## UWB asset localization (paper Table 1, Fig. 9)\n\n"
        f"Simulated test room, seed {seed}; device bias calibrated on beacon {summary['calibration_beacon']}: "
        f"{summary['bias_m']:.3f} m. The robot steers on, and the tag positions are, its own estimate "
        f"({summary['localization']}; {summary['pose_rmse_m']:.3f} m RMSE against the truth during the survey).\n\n"
        + "\n".join(rows)
        + f"\n\nMean error x {summary['mean_error_x_m']:.3f} m, y {summary['mean_error_y_m']:.3f} m "
          f"(paper: {PAPER_TABLE_1['mean_error_x_m']} / {PAPER_TABLE_1['mean_error_y_m']} m). The same survey "
          f"on the simulator's true poses: x {on_truth['mean_error_x_m']:.3f} m, y {on_truth['mean_error_y_m']:.3f} m."
          "\n\n"
          "![UWB estimates](uwb_fig9.png)\n\n"
          "**Beyond the paper: the active survey.** From CORRIDOR SUD the robot heads for the test room; "
          "once the ranges pin a beacon's rough position it drives a zigzag round it and locates it from "
          "what it heard in the beacon's room (on its own estimate, with the device bias known):\n\n"
          "| beacon | result | error (m) | windows | robot time (s) | collisions |\n|---|---|---|---|---|---|\n"
          + "\n".join(_survey_row(r) for r in summary["active_survey"]) + "\n", summary, paper=PAPER)
    return summary


def _plot_fig9(building: Building, summary: dict, path: Path) -> None:
    """Fig. 9's picture: the test room, its boxes, the laps, and per beacon the truth, the window
    estimates, their mean and 1-σ ellipse."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse, Rectangle

    fig, ax = plt.subplots(figsize=(8, 4.6))
    room = building.space(layout.TEST_ROOM)
    ax.fill(*room.footprint.exterior.xy, color=(0.93, 0.95, 1.0))
    for item in layout.BOXES:
        (cx, cy), (sx, sy) = item.centre, item.size_m
        ax.add_patch(Rectangle((cx - sx / 2, cy - sy / 2), sx, sy, color="peru", alpha=0.7))
        ax.text(cx, cy, f"box {item.height_m} m", ha="center", va="center", fontsize=7)
    loop = np.array(LOOP + LOOP[:1])
    ax.plot(loop[:, 0], loop[:, 1], ":", color="grey", label="robot laps")
    for r in summary["beacons"]:
        if not r["found"]:
            continue
        tx, ty = r["truth"][:2]
        ax.plot(tx, ty, "k+", markersize=12)
        est = np.array(r["estimates"])
        ax.plot(est[:, 0], est[:, 1], ".", color="tab:blue", alpha=0.4)
        mx, my = r["mean_estimate"]
        ax.plot(mx, my, "o", color="tab:red")
        a, b, angle = r["ellipse_1sigma_m"]
        ax.add_patch(Ellipse((mx, my), 2 * a, 2 * b, angle=math.degrees(angle), fill=False, color="tab:red"))
        ax.annotate(r["id"], (tx, ty), textcoords="offset points", xytext=(6, 6), fontsize=8)
    ax.set_aspect("equal")
    ax.set_title("UWB beacons in SALLE D'ESSAI: truth (+), window estimates (·), mean (o) and 1-σ ellipse")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _survey_row(r: dict) -> str:
    found = (f"done | {r['error_m']:.3f} | {r['windows']}" if r["phase"] == "done"
             else f"{r['phase']}: {r['reason']} | – | –")
    return f"| {r['id']} | {found} | {r['sim_time_s']:.0f} | {r['collisions']} |"
