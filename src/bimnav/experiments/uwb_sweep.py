"""The radio model's sensitivity sweep: the test-room survey's own drive (its poses and lines of sight,
recorded by :func:`~bimnav.experiments.uwb_room.radio_geometry`) heard again by the simulator's radio
model (:mod:`bimnav.sim.radio`) with each of its chosen numbers moved, located again, and scored
against the headline (every beacon within :data:`WITHIN_M`) and Table 1."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from bimnav.app.sanitize import markdown_text as md
from bimnav.app.sanitize import plot_text
from bimnav.building import Building
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import plot_sweep
from bimnav.experiments.uwb_room import PAPER_TABLE_1, locate_test_room
from bimnav.sim.radio import uwb_readings
from bimnav.sim.simulator import SensorSpec


def radio_ranges(trace: np.ndarray, beacon_ids: tuple[str, ...], sensors: SensorSpec, rng: np.random.Generator,
                 *, nlos_share: float = 0.0) -> dict[str, np.ndarray]:
    """The ranges of a recorded survey (:func:`~bimnav.experiments.uwb_room.radio_geometry`'s rows) heard
    again by the simulator's radio model (:func:`bimnav.sim.radio.uwb_readings`) with ``sensors``'
    numbers; ``nlos_share``, beyond the simulator's geometry: a clear line taken as blocked with this
    probability (people, equipment). Per beacon, N×4: the paired pose's x, y, the tag's z, the range."""
    kept, measured = uwb_readings(trace[:, 4], trace[:, 5] > 0, sensors, rng, nlos_share=nlos_share)
    rows = np.column_stack([trace[:, 1:4], measured])
    return {b: rows[kept & (trace[:, 0] == i)] for i, b in enumerate(beacon_ids)}


# the radio model's chosen numbers (``SensorSpec.uwb_*``, ``sim/simulator.py``) and the values the sweep hears
# the test-room survey again with; the NLOS bias as a multiple of the model's interval
UWB_SWEEP = {
    "uwb_noise_m": ("range noise σ (m)", (0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8)),
    "nlos_bias_scale": ("NLOS bias (× the model's 0.1–0.6 m)", (0.0, 0.5, 1.0, 2.0, 4.0, 8.0)),
    "nlos_share": ("clear lines taken as NLOS (share)", (0.0, 0.1, 0.25, 0.5, 0.75, 1.0)),
    "uwb_outlier_p": ("outlier probability", (0.0, 0.03, 0.1, 0.2, 0.3, 0.4, 0.5)),
}
WITHIN_M = paper.section("uwb")["within_m"]  # the headline: every test-room beacon within this of its truth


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


def sweep_section(sweep: dict) -> str:
    beacons = sorted({b for name in UWB_SWEEP for p in sweep[name]["points"] for b in p["per_beacon"]})
    spec = SensorSpec()
    lines = ["### Sensitivity to the radio model (chosen, not measured on this site)", "",
             f"The simulator's UWB model (`SensorSpec.uwb_*` in `sim/simulator.py`: {spec.uwb_noise_m:g} m noise, "
             f"a {spec.uwb_bias_m:g} m device bias, NLOS bias uniform in "
             f"{spec.uwb_nlos_bias_m[0]:g}–{spec.uwb_nlos_bias_m[1]:g} m where a box or wall blocks the "
             f"line, {spec.uwb_outlier_p:g} outliers of {spec.uwb_outlier_m[0]:g}–{spec.uwb_outlier_m[1]:g} m, "
             f"{spec.uwb_dropout_p:g} dropouts) follows "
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


def plot_uwb_sweep(sweep: dict, path: Path) -> None:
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
