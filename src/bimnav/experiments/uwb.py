"""Paper Table 1 and Fig. 9, in the digital twin: four beacons on equipment in the test room.

The robot laps the test room (its boxes leave the line of sight to one beacon grazing a box, as
the paper's tag 36 was partly occluded); ranges come from the simulator's radio, whose noise
model follows the real logs in ``shared/uwb`` (5 cm noise, a 0.2 m device bias, NLOS bias and
outliers, dropouts). The device bias is calibrated on one beacon at a known position (A2, in
clear view), the other three are located: 20 detections of 70 positions each. As on the real robot,
the tag's positions are the robot's own estimate (the BIM-aware bridge), which it also steers on;
the simulator's truth only scores — and, for comparison, a second survey on the true poses shows
how much of the error localization adds. Beyond the paper: the active survey of each beacon over
seeds 0–9 (``--seeds``), with the tag's bias calibrated on another beacon or estimated by the
survey (never the simulator's), and every anchor of the shared real logs beside the paper's plain
method.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from shapely.geometry import Point

from bimnav.experiments import parallel
from bimnav.experiments.report import headline, plot_sweep, show, spread, write_section
from bimnav.app.sanitize import markdown_text as md
from bimnav.app.sanitize import plot_text
from bimnav.building import Asset, Building
from bimnav.building import demo as layout
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, ControllerConfig, MissionRuntime, PurePursuit, Site
from bimnav.sim import Simulator, demo_world
from bimnav.sim.robot import SensorSpec
from bimnav.uwb import calibrate_bias, ellipse, locate

BEACON_IDS = tuple(b.id for b in layout.BEACONS)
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
                     speed_mps: float = 0.5, min_step_m: float = 0.25, localization: str = "bridge",
                     trace: list | None = None) -> dict:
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


def locate_test_room(building: Building, arrays: dict[str, np.ndarray], truth: dict, *, calibration_beacon: str = "A2",
                     detections: int = 20, min_step_m: float = 0.25) -> dict:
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
    """One radio sweep's geometry, for :func:`radio_ranges` to hear again under another radio model: per
    beacon (all of them, those the sweep dropped too) its index, the pose the survey paired the ranges
    with (its estimate), the tag's height, the true range from the tag (``heard``: one of the sweep's
    ranges, which carries the tag's true position) and whether the line of sight is blocked, as the
    simulator decides it."""
    from bimnav.sim._raycast import line_blocked

    tag = (heard.tag_x_m, heard.tag_y_m, heard.tag_z_m)
    tx, ty = world.local(tag[0], tag[1])
    out = []
    for i, beacon in enumerate(world.beacons):
        lx, ly = world.local(beacon.position_m[0], beacon.position_m[1])
        blocked = line_blocked(world.heights, tx, ty, tag[2], lx, ly, beacon.position_m[2], world.resolution_m)
        out.append((i, pose.x_m, pose.y_m, tag[2], math.dist(tag, beacon.position_m), float(blocked)))
    return out


def radio_ranges(trace: np.ndarray, beacon_ids: tuple[str, ...], sensors: SensorSpec, rng: np.random.Generator,
                 *, nlos_share: float = 0.0) -> dict[str, np.ndarray]:
    """The ranges of a recorded survey (:func:`radio_geometry`'s rows) heard again by the simulator's radio
    model (``sim/robot.py``: a dropout, the device bias, Gaussian noise, a uniform NLOS bias where the
    line of sight is blocked, an outlier) with ``sensors``' numbers; ``nlos_share``, beyond the
    simulator's geometry: a clear line taken as blocked with this probability (people, equipment).
    Per beacon, N×4: the paired pose's x, y, the tag's z, the range."""
    n = len(trace)
    true_range, blocked = trace[:, 4], trace[:, 5] > 0
    kept = rng.random(n) >= sensors.uwb_dropout_p
    measured = true_range + sensors.uwb_bias_m + rng.normal(0.0, sensors.uwb_noise_m, n)
    blocked = blocked | (rng.random(n) < nlos_share)
    low, high = sensors.uwb_nlos_bias_m
    measured += np.where(blocked, rng.uniform(low, high, n), 0.0)
    measured += np.where(rng.random(n) < sensors.uwb_outlier_p, rng.uniform(0.5, 3.0, n), 0.0)
    rows = np.column_stack([trace[:, 1:4], measured])
    return {b: rows[kept & (trace[:, 0] == i)] for i, b in enumerate(beacon_ids)}


# the radio model's chosen numbers (``SensorSpec.uwb_*``, ``sim/robot.py``) and the values the sweep hears
# the test-room survey again with; the NLOS bias as a multiple of the model's interval
UWB_SWEEP = {
    "uwb_noise_m": ("range noise σ (m)", (0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8)),
    "nlos_bias_scale": ("NLOS bias (× the model's 0.1–0.6 m)", (0.0, 0.5, 1.0, 2.0, 4.0, 8.0)),
    "nlos_share": ("clear lines taken as NLOS (share)", (0.0, 0.1, 0.25, 0.5, 0.75, 1.0)),
    "uwb_outlier_p": ("outlier probability", (0.0, 0.03, 0.1, 0.2, 0.3, 0.4, 0.5)),
}
WITHIN_M = 0.15  # the headline: every test-room beacon within this of its truth


def uwb_sensitivity(building: Building, trace: list, truth: dict, *, draws: int = 2, min_step_m: float = 0.25,
                    detections: int = 20) -> dict:
    """How the test-room survey's headline (every located beacon's mean error within :data:`WITHIN_M`,
    and Table 1's mean errors) moves with each number of the radio model (:data:`UWB_SWEEP`), the others
    at the model's: the survey's own drive (its poses and lines of sight, ``trace``) heard again
    :func:`radio_ranges` ``draws`` times per value, the same draws (seeds 0 …) at every value."""
    default = SensorSpec()
    rows = np.asarray(trace, dtype=float)
    beacon_ids = tuple(truth)
    out: dict = {"draws": draws, "within_m": WITHIN_M, "paper": PAPER_TABLE_1, "ranges": int(len(rows)),
                 "blocked_share": {b: float(rows[rows[:, 0] == i, 5].mean()) for i, b in enumerate(beacon_ids)}}
    jobs = [(str(building.source), rows, truth, name, value, draws, detections, min_step_m)
            for name, (_, values) in UWB_SWEEP.items() for value in values]
    done = iter(parallel.pmap(_sweep_point, jobs, label="radio model sweep"))
    for name, (label, values) in UWB_SWEEP.items():
        points = [next(done) for _ in values]
        model_value = {"nlos_bias_scale": 1.0, "nlos_share": 0.0}.get(name, getattr(default, name, None))
        out[name] = {"label": label, "default": model_value, "points": points,
                     "stops_holding": next((p["value"] for p in points if not p["holds"]), None),
                     "stops_beating_paper": next((p["value"] for p in points if not p["beats_paper"]), None)}
    return out


def _sweep_point(job: tuple) -> dict:
    """One value of one radio parameter (for :func:`~bimnav.experiments.parallel.pmap`): the survey's
    drive heard again ``draws`` times, located, scored per beacon."""
    source, rows, truth, name, value, draws, detections, min_step_m = job
    building, default, share = parallel.building(source), SensorSpec(), 0.0
    if name == "nlos_bias_scale":
        low, high = default.uwb_nlos_bias_m
        sensors = dataclasses.replace(default, uwb_nlos_bias_m=(low * value, high * value))
    elif name == "nlos_share":
        sensors, share = default, value
    else:
        sensors = dataclasses.replace(default, **{name: value})
    beacon_ids = tuple(truth)
    runs = [locate_test_room(building, radio_ranges(rows, beacon_ids, sensors, np.random.default_rng(draw),
                                                    nlos_share=share), truth,
                             detections=detections, min_step_m=min_step_m) for draw in range(draws)]
    per_beacon = {}
    for b in beacon_ids:
        mine = [next(r for r in run["beacons"] if r["id"] == b) for run in runs if b != run["calibration_beacon"]]
        if not mine:
            continue
        errors = [r["error_m"]["mean"] if r["found"] else math.inf for r in mine]
        # None: on some draw no window held
        per_beacon[b] = {"mean_m": _finite(np.mean(errors)), "worst_m": _finite(max(errors)),
                         "located": sum(r["found"] for r in mine)}
    table1 = [(run["mean_error_x_m"], run["mean_error_y_m"]) for run in runs]
    beats = all(x is not None and y is not None and x <= PAPER_TABLE_1["mean_error_x_m"]
                and y <= PAPER_TABLE_1["mean_error_y_m"] for x, y in table1)
    holds = all(v["worst_m"] is not None and v["worst_m"] <= WITHIN_M for v in per_beacon.values())
    return {"value": value, "per_beacon": per_beacon, "holds": holds, "beats_paper": beats,
            "bias_m": float(np.mean([run["bias_m"] for run in runs])),
            "mean_error_x_m": _finite(np.mean([x if x is not None else math.inf for x, _ in table1])),
            "mean_error_y_m": _finite(np.mean([y if y is not None else math.inf for _, y in table1]))}


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _uwb_sweep_text(sweep: dict) -> str:
    beacons = sorted({b for name in UWB_SWEEP for p in sweep[name]["points"] for b in p["per_beacon"]})
    lines = ["### Sensitivity to the radio model (chosen, not measured on this site)", "",
             f"The simulator's UWB model (`SensorSpec.uwb_*` in `sim/robot.py`: {SensorSpec().uwb_noise_m:g} m noise, "
             f"a {SensorSpec().uwb_bias_m:g} m device bias, NLOS bias uniform in "
             f"{SensorSpec().uwb_nlos_bias_m[0]:g}–{SensorSpec().uwb_nlos_bias_m[1]:g} m where a box or wall blocks the "
             f"line, {SensorSpec().uwb_outlier_p:g} outliers of 0.5–3 m, {SensorSpec().uwb_dropout_p:g} dropouts) follows "
             "the shared real logs but was chosen. Each number moved, the others kept: the test-room survey's own drive "
             f"above (seed 0, its poses and lines of sight; {sweep['ranges']} beacon-sweeps) heard again by the radio "
             f"{sweep['draws']} times per value (the same draws at every value), calibrated and located as above. "
             "Per beacon the mean error of its windows (m; mean over the draws, the worst draw in brackets, "
             f"✗ where no window held); *holds*: every beacon within {sweep['within_m']:g} m on every draw; *Table 1*: "
             f"the mean errors x / y below the paper's {PAPER_TABLE_1['mean_error_x_m']} / "
             f"{PAPER_TABLE_1['mean_error_y_m']} m on every draw. Share of each beacon's ranges whose line of sight "
             "is blocked on this drive: " + ", ".join(f"{md(b)} {v:.0%}" for b, v in sweep["blocked_share"].items()) + ".",
             "", "| parameter | value | " + " | ".join(md(b) for b in beacons) + " | holds | Table 1 (x / y, m) |",
             "|---|---|" + "---|" * len(beacons) + "---|---|"]
    said = []
    for name in UWB_SWEEP:
        entry = sweep[name]
        for p in entry["points"]:
            mark = " (the model's)" if p["value"] == entry["default"] else ""
            cells = " | ".join(f"{p['per_beacon'][b]['mean_m']:.3f} ({p['per_beacon'][b]['worst_m']:.3f})"
                               if p["per_beacon"][b]["worst_m"] is not None else "✗" for b in beacons)
            table1 = ("✗" if p["mean_error_x_m"] is None or p["mean_error_y_m"] is None
                      else f"{p['mean_error_x_m']:.3f} / {p['mean_error_y_m']:.3f}")
            lines.append(f"| {entry['label']} | {p['value']:g}{mark} | {cells} | {'yes' if p['holds'] else 'no'} | "
                         f"{table1} |")
        stop, paper = entry["stops_holding"], entry["stops_beating_paper"]
        within = (f"every beacon within {sweep['within_m']:g} m up to {_before(entry, stop)}, not from {stop:g}"
                  if stop is not None else f"every beacon within {sweep['within_m']:g} m at every value tried "
                  f"(up to {entry['points'][-1]['value']:g})")
        table1 = (f"up to {_before(entry, paper)}, not from {paper:g}" if paper is not None else "at every value")
        said.append(f"- **{entry['label']}**: {within}; Table 1's errors below the paper's {table1}.")
    return "\n".join(lines + ["", "Where the headline stops holding:", "", *said])


def _before(entry: dict, value: float) -> str:
    values = [p["value"] for p in entry["points"]]
    i = values.index(value)
    return f"{values[i - 1]:g}" if i else "(not even at the lowest value)"


def _plot_uwb_sweep(sweep: dict, path: Path) -> None:
    panels = []
    for name in UWB_SWEEP:
        entry = sweep[name]
        beacons = sorted({b for p in entry["points"] for b in p["per_beacon"]})
        panels.append({"label": entry["label"], "default": entry["default"], "x": [p["value"] for p in entry["points"]],
                       "series": [{"label": f"beacon {plot_text(b)}",
                                   "y": [_capped(p["per_beacon"][b]["mean_m"]) for p in entry["points"]],
                                   "low": [_capped(p["per_beacon"][b]["mean_m"]) for p in entry["points"]],
                                   "high": [_capped(p["per_beacon"][b]["worst_m"]) for p in entry["points"]]}
                                  for b in beacons]})
    plot_sweep(panels, path, ylabel="window error (m; mean, band to the worst draw)",
               title=f"The test-room survey against the radio model's chosen numbers ({sweep['draws']} draws a value)",
               hlines=[(sweep["within_m"], f"{sweep['within_m']:g} m", {"color": "tab:red", "ls": "--"})])


def _capped(error: float | None, top: float = 1.0) -> float:
    return top if error is None else min(error, top)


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


def survey_beacon(building: Building, beacon_id: str, *, seed: int = 0, site: Site | None = None,
                  bias_m: float | None = None) -> dict:
    """Beyond the paper: the active survey of one beacon, from CORRIDOR SUD. The robot heads for the
    test room on the bridge's estimate; once the ranges pin the beacon's rough position it drives
    the survey pattern round it, and locates it from what it heard there (single windows, not the
    lapped room's twenty). ``bias_m``: the tag's range bias as calibrated on beacons at known
    positions (``uwb-calibrate``); None: the survey estimates it. Never the simulator's own."""
    site = site or Site(building)
    grid = site.grid()
    world = demo_world(building, grid, walker=False)
    beacon = next(b for b in world.beacons if b.id == beacon_id)
    simulator = Simulator(world, Pose2D(15.0, 1.5, 0.0), seed=seed, robot=site.robot)
    poses = LocalizedPose(grid, simulator.true_pose(), mode="bridge", seed=seed)
    runtime = MissionRuntime(site, grid, simulator, poses)
    survey = BeaconSurvey(runtime, beacon_id, anchor_z=beacon.position_m[2], bias_m=bias_m)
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
        out |= {"estimate": [r.x_m, r.y_m], "windows": r.detections, "quality": r.quality, "bias_m": r.bias_m,
                "bias_estimated": r.bias_std_m is not None, "std_m": [r.std_x_m, r.std_y_m],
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


def across_seeds(values: list[float], *, resamples: int = 2000) -> dict:
    """Median, worst and a bootstrap 95 % interval of the median (percentile method, fixed seed)."""
    data = np.asarray(values, dtype=float)
    rng = np.random.default_rng(0)
    medians = np.median(rng.choice(data, size=(resamples, len(data))), axis=1)
    return {"n": len(data), "median": float(np.median(data)), "worst": float(data.max()),
            "ci95": [float(np.percentile(medians, 2.5)), float(np.percentile(medians, 97.5))]}


def reference_beacon(beacon_id: str) -> str:
    """The beacon at a known position whose calibration a survey of ``beacon_id`` uses: A2 (in clear
    view), or A3 for A2 itself — never the beacon surveyed."""
    return "A3" if beacon_id == "A2" else "A2"


CALIBRATION_SPOTS = {"A2": (9.0, 4.0), "A3": (9.0, 7.0)}  # in SALLE D'ESSAI, in clear view of the beacon


def calibrate_tag(building: Building, reference: str, *, seed: int = 0, seconds: float = 10.0) -> float:
    """The tag's range bias as ``bimnav uwb-calibrate`` measures it: the robot stands at a surveyed spot
    in clear view of ``reference``, a beacon at a known position, for ``seconds``, and the median of
    range − distance is taken. Only the ranges and the known positions: not the simulator's bias."""
    grid = build_occupancy_grid(building)
    world = demo_world(building, grid, walker=False)
    spot = CALIBRATION_SPOTS[reference]
    simulator = Simulator(world, Pose2D(spot[0], spot[1], 0.0), seed=seed)
    known = next(b for b in world.beacons if b.id == reference).position_m
    heard = []
    while simulator.time_s < seconds:
        simulator.advance(0.05)
        heard += [r.range_m for r in simulator.uwb_ranges() if r.beacon_id == reference]
    tag = np.tile([spot[0], spot[1], simulator.robot.uwb_tag_height_m], (len(heard), 1))
    return calibrate_bias(tag, np.array(heard), np.tile(known, (len(heard), 1)))


def _survey_job(job: tuple[str, str, int, float | None]) -> dict:
    source, beacon_id, seed, bias = job
    return survey_beacon(parallel.building(source), beacon_id, seed=seed, bias_m=bias)


def _test_room_job(job: tuple[str, int, str]) -> tuple[dict, list]:
    """The test-room survey on ``localization`` (for :func:`~bimnav.experiments.parallel.pmap`), and
    its radio sweeps' geometry."""
    source, seed, localization = job
    trace: list = []
    return survey_test_room(parallel.building(source), seed=seed, localization=localization, trace=trace), trace


def survey_across_seeds(building: Building, seeds: list[int]) -> dict:
    """The active survey of every beacon on each seed, with the tag's bias calibrated on another
    beacon (:func:`reference_beacon`, :func:`calibrate_tag`) and with the bias estimated by the survey
    itself; the runs are independent (:func:`~bimnav.experiments.parallel.pmap`)."""
    calibration = {ref: calibrate_tag(building, ref) for ref in sorted(set(map(reference_beacon, BEACON_IDS)))}
    jobs = [(str(building.source), b, seed, bias) for seed in seeds for b in BEACON_IDS
            for bias in (calibration[reference_beacon(b)], None)]
    with parallel.workers():  # as before: on the cores, even when called alone
        results = parallel.pmap(_survey_job, jobs, label="active surveys")
    runs: dict[str, list[dict]] = {"calibrated": results[0::2], "estimated": results[1::2]}
    table = {}
    for kind, done in runs.items():
        for b in BEACON_IDS:
            mine = [r for r in done if r["id"] == b]
            errors = [r["error_m"] for r in mine if r["phase"] == "done"]
            table[f"{kind}/{b}"] = {"beacon": b, "bias": kind, "done": len(errors), "runs": len(mine),
                                    "within_0_15_m": sum(e <= 0.15 for e in errors),
                                    "collisions": sum(r["collisions"] for r in mine),
                                    **(across_seeds(errors) if errors else {})}
    return {"seeds": list(seeds), "calibration_m": calibration, "per_beacon": table, "runs": runs}


def real_logs(root: Path | None = None) -> dict:
    """Per anchor of every shared log (``shared/uwb``): bimnav's error and the paper's plain method's,
    the bias calibrated on the run's other anchors (uwb-calibrate's way). Empty where the logs are absent."""
    from bimnav.experiments.report import find_model
    from bimnav.app.uwb_files import read_anchors, read_ranges
    from bimnav.uwb import plain_fit

    if root is None:
        shared_ifc = find_model(".")  # the shared folder's ifc/ itself, where it is here
        root = shared_ifc.parent / "uwb" if shared_ifc is not None else Path("/nonexistent")
    out: dict[str, list[dict]] = {}
    for dataset in ("rcv_uwb", "hanyang_outdoor"):
        if not (root / dataset / "ranges.csv").exists():
            continue
        log = read_ranges(root / dataset / "ranges.csv")
        anchors = read_anchors(root / dataset / "anchors.csv")
        rows = []
        for (seq, tag, anchor), (_, p, r) in sorted(log.groups.items()):
            others = [k for k in log.groups if k[:2] == (seq, tag) and k[2] != anchor]
            bias = calibrate_bias(np.vstack([log.groups[k][1] for k in others]),
                                  np.concatenate([log.groups[k][2] for k in others]),
                                  np.vstack([np.tile(anchors[k[2]], (len(log.groups[k][2]), 1)) for k in others]))
            x, y, z = anchors[anchor]
            found = locate(anchor, p, r, anchor_z=z, bias_m=bias)
            plain = plain_fit(p, r, anchor_z=z, bias_m=bias)
            rows.append({"anchor": anchor, "bias_m": bias, "plain_error_m": float(math.dist(plain, (x, y))),
                         "error_m": None if found is None else float(math.dist((found.x_m, found.y_m), (x, y))),
                         "quality": None if found is None else found.quality,
                         "windows": 0 if found is None else found.detections,
                         "ranges_gated": 0 if found is None else found.ranges_gated,
                         "std_m": None if found is None else [found.std_x_m, found.std_y_m]})
        out[dataset] = rows
    return out


def write_uwb_experiment(building: Building, out_dir: Path, *, seed: int = 0, seeds: int = 10,
                         sweep_draws: int = 2) -> dict:
    """``bimnav experiment uwb``: summary.json, a Table-1-style Markdown section, a Fig-9-style plot,
    and a copy of the model with the beacons written back (``with_assets.ifc``); the active survey of
    each beacon over ``seeds`` seeds (0, 1, …), the shared real logs against the paper's plain method, and
    the radio model's sensitivity sweep (``sweep_draws`` draws a value; 0: none)."""
    from bimnav.ifc.assets import write_assets

    out_dir.mkdir(parents=True, exist_ok=True)
    others = [s for s in range(seeds) if s != seed]  # Table 1 over the seeds: the survey on the others too
    (summary, trace), (on_truth, _), *more = parallel.pmap(
        _test_room_job, [(str(building.source), s, localization) for s, localization in
                         [(seed, "bridge"), (seed, "truth"), *((s, "bridge") for s in others)]],
        label="test-room surveys")
    summary["on_true_poses"] = {k: on_truth[k] for k in ("mean_error_x_m", "mean_error_y_m", "bias_m")}
    summary["table1_seeds"] = _table1_seeds({seed: summary, **{s: run for s, (run, _) in zip(others, more, strict=True)}})
    summary["headline"] = _headline(summary["table1_seeds"])
    summary["survey_seeds"] = survey_across_seeds(building, list(range(seeds)))
    calibration = summary["survey_seeds"]["calibration_m"]
    # the seed's own surveys, with the calibrated bias: those of the seeds' table where it is one of them
    summary["active_survey"] = ([r for r in summary["survey_seeds"]["runs"]["calibrated"] if r["seed"] == seed]
                                if seed < seeds else
                                [survey_beacon(building, b, seed=seed, bias_m=calibration[reference_beacon(b)])
                                 for b in BEACON_IDS])
    summary["real_logs"] = real_logs()
    summary["detected_at"] = datetime.now(UTC).isoformat(timespec="seconds")
    write_assets(building.source, out_dir / "with_assets.ifc", found_assets(building, summary))
    _plot_fig9(building, summary, out_dir / "uwb_fig9.png")
    sweep_text = ""
    if sweep_draws:
        truth = {b.id: b.position_m for b in layout.BEACONS}  # the world's beacons, in its order
        summary["sensitivity"] = uwb_sensitivity(building, trace, truth, draws=sweep_draws)
        _plot_uwb_sweep(summary["sensitivity"], out_dir / "uwb_sensitivity.png")
        sweep_text = ("\n\n" + _uwb_sweep_text(summary["sensitivity"])
                      + "\n\n![error per beacon against each radio parameter](uwb_sensitivity.png)\n")
    rows = ["| beacon | mean err x (m) | min | max | mean err y (m) | min | max | mean dist (m) | min | max |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in summary["beacons"]:
        if r["found"]:
            ex, ey, ed = r["error_x_m"], r["error_y_m"], r["error_m"]
            rows.append(f"| {md(r['id'])} | {ex['mean']:.3f} | {ex['min']:.3f} | {ex['max']:.3f} | {ey['mean']:.3f} | "
                        f"{ey['min']:.3f} | {ey['max']:.3f} | {ed['mean']:.3f} | {ed['min']:.3f} | {ed['max']:.3f} |")
    write_section(out_dir, "uwb",
        "## UWB asset localization (paper Table 1, Fig. 9)\n\n"
        f"Simulated test room, seed {seed}; device bias calibrated on beacon {md(summary['calibration_beacon'])}: "
        f"{summary['bias_m']:.3f} m. The robot steers on, and the tag positions are, its own estimate "
        f"({summary['localization']}; {summary['pose_rmse_m']:.3f} m RMSE against the truth during the survey).\n\n"
        + "\n".join(rows)
        + f"\n\nMean error x {summary['mean_error_x_m']:.3f} m, y {summary['mean_error_y_m']:.3f} m "
          f"(paper: {PAPER_TABLE_1['mean_error_x_m']} / {PAPER_TABLE_1['mean_error_y_m']} m). The same survey "
          f"on the simulator's true poses: x {on_truth['mean_error_x_m']:.3f} m, y {on_truth['mean_error_y_m']:.3f} m. "
          f"The same survey on each of seeds {_seed_range(summary['table1_seeds']['seeds'])} (mean [bootstrap 95 % "
          f"interval], worst): x {show(summary['table1_seeds']['x'], 3, ' m')}, "
          f"y {show(summary['table1_seeds']['y'], 3, ' m')}."
          "\n\n"
          "![UWB estimates](uwb_fig9.png)\n\n"
          "**Beyond the paper: the active survey.** From CORRIDOR SUD the robot heads for the test room; "
          "once the ranges pin a beacon's rough position it drives a zigzag round it and locates it from "
          "what it heard in the beacon's room (on its own estimate; the tag's bias calibrated, as "
          "`uwb-calibrate` does, on another beacon at a known position: A2, or A3 for A2):\n\n"
          "| beacon | result | error (m) | windows | robot time (s) | collisions |\n|---|---|---|---|---|---|\n"
          + "\n".join(_survey_row(r) for r in summary["active_survey"]) + "\n\n"
          + _seeds_section(summary["survey_seeds"]) + _real_logs_section(summary["real_logs"]) + sweep_text,
        summary, paper=PAPER)
    return summary


def _table1_seeds(runs: dict[int, dict]) -> dict:
    """Table 1's mean errors (over the located beacons) of the test-room survey on each seed, with their
    spread (:func:`~bimnav.experiments.report.spread`; None where no beacon was located)."""
    seeds = sorted(runs)
    out: dict = {"seeds": seeds}
    for axis in ("x", "y"):
        values = [runs[s][f"mean_error_{axis}_m"] for s in seeds]
        out[axis] = {**spread([v for v in values if v is not None]), "per_seed": values,
                     "missed": sum(v is None for v in values)}
    return out


def _seed_range(seeds: list[int]) -> str:
    contiguous = len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1))
    return f"{seeds[0]}–{seeds[-1]}" if contiguous else ", ".join(map(str, seeds))


def _headline(table1: dict) -> list[dict]:
    """The report's first-table rows: Table 1's mean errors, the paper's beside ours over the seeds."""
    rows = []
    for axis in ("x", "y"):
        figure, paper = table1[axis], PAPER_TABLE_1[f"mean_error_{axis}_m"]
        if not figure["n"]:
            agrees = "no: no beacon located on any seed"
        elif figure["missed"]:
            agrees = f"no: no beacon located on {figure['missed']} of {len(table1['seeds'])} seeds"
        elif figure["worst"] <= paper:
            agrees = "yes: a smaller error than the paper's on every seed"
        elif figure["high"] <= paper:
            agrees = "partly: smaller on average, not on every seed"
        else:
            agrees = "no: not smaller than the paper's"
        rows.append(headline(f"Table 1: mean error {axis} over the test room's beacons (the robot's estimate)",
                             f"{paper:g} m", show(figure, 3, " m"), agrees))
    return rows


def _seeds_section(seeds: dict) -> str:
    rows = ["| beacon | bias | located | within 0.15 m | median (m) | bootstrap 95 % of the median | worst (m) |",
            "|---|---|---|---|---|---|---|"]
    for r in seeds["per_beacon"].values():
        figures = (f"{r['median']:.3f} | {r['ci95'][0]:.3f}–{r['ci95'][1]:.3f} | {r['worst']:.3f}" if r["done"]
                   else "– | – | –")
        rows.append(f"| {md(r['beacon'])} | {r['bias']} | {r['done']}/{r['runs']} | {r['within_0_15_m']}/{r['done']} | "
                    f"{figures} |")
    return (f"**The active survey over seeds {seeds['seeds'][0]}–{seeds['seeds'][-1]}**, per beacon: the tag's bias "
            "calibrated on another beacon (`uwb-calibrate`'s way), or estimated by the survey from the pattern's "
            "own ranges; the simulator's bias is never read.\n\n" + "\n".join(rows) + "\n\n")


def _real_logs_section(logs: dict) -> str:
    if not logs:
        return ""
    rows = ["| log | anchor | bimnav (m) | paper's plain LS (m) | quality | windows | ranges gated |",
            "|---|---|---|---|---|---|---|"]
    for dataset, anchors in logs.items():
        for a in anchors:
            error = "not placed" if a["error_m"] is None else f"{a['error_m']:.3f}"
            rows.append(f"| {md(dataset)} | {md(a['anchor'])} | {error} | {a['plain_error_m']:.3f} | {a['quality']} | "
                        f"{a['windows']} | {a['ranges_gated']} |")
    return ("**Real logs** (`shared/uwb`, each anchor against its ground truth, the bias calibrated on the "
            "run's other anchors): bimnav's robust fit over all the gated ranges, beside the paper's plain "
            "least squares over all of them.\n\n" + "\n".join(rows) + "\n")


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
             else f"{r['phase']}: {md(r['reason'], max_chars=300)} | – | –")
    return f"| {md(r['id'])} | {found} | {r['sim_time_s']:.0f} | {r['collisions']} |"
