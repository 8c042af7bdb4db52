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

import math
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from shapely.geometry import Point

from bimnav.app.sanitize import markdown_text as md
from bimnav.building import Asset, Building
from bimnav.building import demo as layout
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import headline, show, spread, write_section
from bimnav.experiments.uwb_room import LOOP, PAPER_TABLE_1, survey_test_room
from bimnav.experiments.uwb_survey import (
    BEACON_IDS,
    real_logs,
    real_logs_section,
    reference_beacon,
    seeds_section,
    survey_across_seeds,
    survey_beacon,
    survey_row,
)
from bimnav.experiments.uwb_sweep import plot_uwb_sweep, sweep_section, uwb_sensitivity

PAPER = paper.section("uwb")["text"]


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


def _test_room_job(job: tuple[str, int, str]) -> tuple[dict, list]:
    """The test-room survey on ``localization`` (for :func:`~bimnav.experiments.parallel.pmap`), and
    its radio sweeps' geometry."""
    source, seed, localization = job
    trace: list = []
    return survey_test_room(parallel.building(source), seed=seed, localization=localization, trace=trace), trace


def write_uwb_experiment(building: Building, out_dir: Path, *, seed: int = 0, seeds: int = 10,
                         sweep_draws: int = 2) -> dict:
    """``bimnav experiment uwb``: summary.json, a Table-1-style Markdown section, a Fig-9-style plot,
    and a copy of the model with the beacons written back (``with_assets.ifc``); the active survey of
    each beacon over ``seeds`` seeds (0, 1, …), the shared real logs against the paper's plain method, and
    the radio model's sensitivity sweep (``sweep_draws`` draws a value; 0: none)."""
    from bimnav.ifc.assets import write_assets

    out_dir.mkdir(parents=True, exist_ok=True)
    summary, trace = _test_room_surveys(building, seed=seed, seeds=seeds)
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
        plot_uwb_sweep(summary["sensitivity"], out_dir / "uwb_sensitivity.png")
        sweep_text = ("\n\n" + sweep_section(summary["sensitivity"])
                      + "\n\n![error per beacon against each radio parameter](uwb_sensitivity.png)\n")
    write_section(out_dir, "uwb", _section_text(summary, seed) + sweep_text, summary, paper=PAPER)
    return summary


def _test_room_surveys(building: Building, *, seed: int, seeds: int) -> tuple[dict, list]:
    """The test-room survey on ``seed`` (the summary, its radio sweeps' geometry), with the same survey on
    the true poses and, for Table 1 over the seeds, on the other seeds of 0 … ``seeds`` − 1."""
    others = [s for s in range(seeds) if s != seed]
    (summary, trace), (on_truth, _), *more = parallel.pmap(
        _test_room_job, [(str(building.source), s, localization) for s, localization in
                         [(seed, "bridge"), (seed, "truth"), *((s, "bridge") for s in others)]],
        label="test-room surveys")
    summary["on_true_poses"] = {k: on_truth[k] for k in ("mean_error_x_m", "mean_error_y_m", "bias_m")}
    summary["table1_seeds"] = _table1_seeds({seed: summary, **{s: run for s, (run, _) in zip(others, more, strict=True)}})
    summary["headline"] = _headline(summary["table1_seeds"])
    return summary, trace


def _section_text(summary: dict, seed: int) -> str:
    """The section's Markdown, Table 1 to the real logs (the sweep's text follows it)."""
    on_truth = summary["on_true_poses"]
    rows = ["| beacon | mean err x (m) | min | max | mean err y (m) | min | max | mean dist (m) | min | max |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in summary["beacons"]:
        if r["found"]:
            ex, ey, ed = r["error_x_m"], r["error_y_m"], r["error_m"]
            rows.append(f"| {md(r['id'])} | {ex['mean']:.3f} | {ex['min']:.3f} | {ex['max']:.3f} | {ey['mean']:.3f} | "
                        f"{ey['min']:.3f} | {ey['max']:.3f} | {ed['mean']:.3f} | {ed['min']:.3f} | {ed['max']:.3f} |")
    return ("## UWB asset localization (paper Table 1, Fig. 9)\n\n"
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
              + "\n".join(survey_row(r) for r in summary["active_survey"]) + "\n\n"
              + seeds_section(summary["survey_seeds"]) + real_logs_section(summary["real_logs"]))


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
