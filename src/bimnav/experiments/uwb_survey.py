"""Beyond the paper: the active survey of each beacon from CORRIDOR SUD (:func:`survey_beacon`), over
seeds, with the tag's bias calibrated as ``bimnav uwb-calibrate`` does (:func:`calibrate_tag`) or
estimated by the survey; and every anchor of the shared real logs beside the paper's plain method
(:func:`real_logs`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bimnav.app.sanitize import markdown_text as md
from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.experiments import paper, parallel
from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import LocalizedPose
from bimnav.navigation import BeaconSurvey, MissionRuntime, Site
from bimnav.sim import Simulator, demo_world
from bimnav.uwb import calibrate_bias, locate

_PAPER = paper.section("uwb")
BEACON_IDS = tuple(b.id for b in layout.BEACONS)
SURVEY_START = (float(_PAPER["survey_start"][0]), float(_PAPER["survey_start"][1]))  # in CORRIDOR SUD
# in SALLE D'ESSAI, in clear view of the beacon
CALIBRATION_SPOTS = {k: (float(x), float(y)) for k, (x, y) in _PAPER["calibration_spots"].items()}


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
    simulator = Simulator(world, Pose2D(*SURVEY_START, 0.0), seed=seed, robot=site.robot)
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


def across_seeds(values: list[float], *, resamples: int = 2000) -> dict:
    """Median, worst and a bootstrap 95 % interval of the median (percentile method, fixed seed)."""
    data = np.asarray(values, dtype=float)
    rng = np.random.default_rng(0)
    medians = np.median(rng.choice(data, size=(resamples, len(data))), axis=1)
    return {"n": len(data), "median": float(np.median(data)), "worst": float(data.max()),
            "ci95": [float(np.percentile(medians, 2.5)), float(np.percentile(medians, 97.5))]}


def reference_beacon(beacon_id: str) -> str:
    """The beacon at a known position whose calibration a survey of ``beacon_id`` uses: the test room's
    calibration beacon (A2, in clear view), or another for that one itself (A3) — never the beacon
    surveyed (``paper.toml``)."""
    return _PAPER["reference_beacons"].get(beacon_id, _PAPER["calibration_beacon"])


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
    from bimnav.app.services.uwb_files import read_anchors, read_ranges
    from bimnav.experiments.report import find_model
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


def seeds_section(seeds: dict) -> str:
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


def real_logs_section(logs: dict) -> str:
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


def survey_row(r: dict) -> str:
    found = (f"done | {r['error_m']:.3f} | {r['windows']}" if r["phase"] == "done"
             else f"{r['phase']}: {md(r['reason'], max_chars=300)} | – | –")
    return f"| {md(r['id'])} | {found} | {r['sim_time_s']:.0f} | {r['collisions']} |"
