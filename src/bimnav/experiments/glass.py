"""Paper Fig. 10, in the digital twin: localization along the glass curtain wall.

The demo building's CORRIDOR SUD runs along a glass curtain wall; with HALL CENTRAL and CORRIDOR
NORD flagged as construction zones, every mission from CORRIDOR OUEST to CORRIDOR EST takes it.
Four ways of steering — the particle filter alone, an EKF fusing every particle-filter pose, the
BIM-aware bridge (in glass zones it fuses the filter's poses at 10 % of their weight and only
through the jump gate), and the paper's switch (pure dead reckoning in glass zones) — each over
several seeds, scored against the simulator's truth: RMSE in the glass zone and elsewhere, the
largest error, estimate jumps of more than 0.5 m in one control period, missions that arrived.

The lidar's glass model (``SensorSpec.glass_*`` in ``sim/simulator.py``) was chosen, not measured: the
sensitivity sweep moves each of its five numbers to a lower and a higher value (the others kept) and
drives the filter alone and the bridge again, to show how the headline — the bridge's RMSE along the
glass against the filter's — moves, and where it stops holding.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from bimnav.building import Building
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import headline, plot_sweep, show, spread, write_section
from bimnav.geometry import Pose2D
from bimnav.localization import LocalizedPose
from bimnav.navigation import MissionRuntime, Site
from bimnav.sim import Simulator, demo_world
from bimnav.sim.simulator import SensorSpec

# each chosen number of the glass model: (the model's value, a lower and a higher one to try)
GLASS_SWEEP = {
    "glass_normal_incidence_deg": (4.0, 30.0),
    "glass_normal_return_p": (0.5, 1.0),
    "glass_oblique_pass_p": (0.4, 0.95),
    "glass_spurious_spread": (0.2, 1.6),
    "glass_mirror_p": (0.2, 0.95),
}

# summary key → (LocalizedPose mode, glass_trust, label)
MODES = {
    "pf": ("pf", 0.0, "particle filter alone"),
    "naive": ("naive", 0.0, "EKF fusing every pose"),
    "bridge": ("bridge", 0.1, "BIM-aware bridge"),
    "bridge_dead_reckoning": ("bridge", 0.0, "the paper's switch: dead reckoning in glass"),
}
_PAPER = paper.section("glass")
START = Pose2D(*_PAPER["start"])
GOAL = _PAPER["goal"]
CLOSED_ROUTES = tuple(_PAPER["closed_routes"])  # flagged, so that every mission takes CORRIDOR SUD
PAPER = _PAPER["text"]


def glass_mission(building: Building, mode: str, seed: int, sensors: SensorSpec | None = None) -> dict:
    """One mission on the estimated pose, ``mode`` a key of :data:`MODES`; the error trace and its scores
    (``sensors``: another lidar glass model than the simulator's default)."""
    site = Site(building)
    for name in CLOSED_ROUTES:
        site.set_hazard(name)
    grid = site.grid()
    simulator = Simulator(demo_world(building, grid), START, seed=seed, sensors=sensors or SensorSpec())
    kind, trust, _ = MODES[mode]
    pose = LocalizedPose(grid, START, mode=kind, seed=seed, glass_trust=trust)
    runtime = MissionRuntime(site, grid, simulator, pose)
    trace: dict[str, list] = {"t": [], "error": [], "glass": [], "dead_reckoning": []}
    last: dict[str, tuple[float, float] | None] = {"truth": None, "estimate": None}
    jumps = [0]

    def record(rt: MissionRuntime) -> None:
        truth, estimate = simulator.true_pose(), pose.pose()
        cell = grid.frame.to_cell(truth.x_m, truth.y_m)
        trace["t"].append(simulator.time_s)
        trace["error"].append(math.dist(truth.xy, estimate.xy))
        trace["glass"].append(bool(grid.frame.contains(cell) and grid.glass_zone[cell]))
        trace["dead_reckoning"].append(pose.dead_reckoning)
        if last["truth"] is not None and last["estimate"] is not None:
            moved_estimate = math.dist(estimate.xy, last["estimate"])
            moved_truth = math.dist(truth.xy, last["truth"])
            jumps[0] += moved_estimate - moved_truth > 0.5
        last["truth"], last["estimate"] = truth.xy, estimate.xy

    runtime.move(GOAL)
    report = runtime.run(max_time_s=300, on_tick=record)
    errors, glass = np.array(trace["error"]), np.array(trace["glass"])
    return {
        "mode": mode, "seed": seed, "outcome": report.outcome.value,
        "rmse_glass_m": float(np.sqrt(np.mean(errors[glass] ** 2))) if glass.any() else None,
        "rmse_elsewhere_m": float(np.sqrt(np.mean(errors[~glass] ** 2))),
        "max_error_m": float(errors.max()), "jumps_over_0_5m": int(jumps[0]),
        "rejected_poses": pose.rejected, "kidnaps": pose.kidnaps, "trace": trace,
    }


def _mission_job(job: tuple[str, str, int, dict | None]) -> dict:
    """One :func:`glass_mission` (for :func:`~bimnav.experiments.parallel.pmap`): the model's file, the
    mode, the seed, the glass model's numbers that differ from the simulator's."""
    source, mode, seed, changed = job
    return glass_mission(parallel.building(source), mode, seed,
                         dataclasses.replace(SensorSpec(), **changed) if changed else None)


def run_glass_experiment(building: Building, *, seeds: int = 10) -> dict:
    jobs = [(str(building.source), mode, seed, None) for mode in MODES for seed in range(seeds)]
    done = iter(parallel.pmap(_mission_job, jobs, label="glass missions"))
    runs = {mode: [next(done) for _ in range(seeds)] for mode in MODES}
    summary = {}
    for mode, results in runs.items():
        summary[mode] = {
            "rmse_glass_m": float(np.mean([r["rmse_glass_m"] for r in results if r["rmse_glass_m"] is not None])),
            "rmse_elsewhere_m": float(np.mean([r["rmse_elsewhere_m"] for r in results])),
            "max_error_m": float(max(r["max_error_m"] for r in results)),
            "jumps_over_0_5m": int(sum(r["jumps_over_0_5m"] for r in results)),
            "jumps_per_seed": [r["jumps_over_0_5m"] for r in results],
            "missions_succeeded": sum(r["outcome"] == "SUCCEEDED" for r in results),
            "seeds": seeds,
            "per_seed": [{k: v for k, v in r.items() if k != "trace"} for r in results],
        }
    return {"summary": summary, "runs": runs}


def glass_sensitivity(building: Building, *, seeds: int = 1, base: dict | None = None) -> dict:
    """The filter alone and the bridge driven again with each glass parameter at its lower and higher
    value (:data:`GLASS_SWEEP`), over ``seeds`` seeds; ``base``: the model's own runs (``runs`` of
    :func:`run_glass_experiment`) for the middle point. Per value: the two RMSEs along the glass, their
    ratio (bridge ÷ filter), the filter's jumps."""
    default = SensorSpec()
    out: dict = {"seeds": seeds}
    values = {name: (lower, getattr(default, name), higher) for name, (lower, higher) in GLASS_SWEEP.items()}
    jobs = [(str(building.source), mode, seed, {name: value}) for name, tried in values.items() for value in tried
            if not (value == getattr(default, name) and base is not None) for mode in ("pf", "bridge")
            for seed in range(seeds)]
    done = iter(parallel.pmap(_mission_job, jobs, label="glass sweep missions"))
    for name in GLASS_SWEEP:
        points = []
        for value in values[name]:
            if value == getattr(default, name) and base is not None:
                runs = {mode: base[mode][:seeds] for mode in ("pf", "bridge")}
            else:
                runs = {mode: [next(done) for _ in range(seeds)] for mode in ("pf", "bridge")}
            pf = [r["rmse_glass_m"] or 0.0 for r in runs["pf"]]
            bridge = [r["rmse_glass_m"] or 0.0 for r in runs["bridge"]]
            points.append({"value": value, "pf_rmse_glass_m": float(np.mean(pf)),
                           "bridge_rmse_glass_m": float(np.mean(bridge)),
                           "ratio": float(np.mean(bridge) / max(np.mean(pf), 1e-9)),
                           "pf_jumps": int(sum(r["jumps_over_0_5m"] for r in runs["pf"])),
                           "bridge_jumps": int(sum(r["jumps_over_0_5m"] for r in runs["bridge"])),
                           "arrived": sum(r["outcome"] == "SUCCEEDED" for m in runs.values() for r in m)})
        out[name] = {"default": getattr(default, name), "points": points}
    return out


def _plot_sensitivity(sweep: dict, path: Path) -> None:
    panels = [{"label": name.removeprefix("glass_"), "default": sweep[name]["default"],
               "x": [p["value"] for p in sweep[name]["points"]],
               "series": [{"label": "particle filter alone", "y": [p["pf_rmse_glass_m"] for p in sweep[name]["points"]]},
                          {"label": "BIM-aware bridge", "style": "s-",
                           "y": [p["bridge_rmse_glass_m"] for p in sweep[name]["points"]]}]}
              for name in GLASS_SWEEP if name in sweep]
    plot_sweep(panels, path, ylabel="RMSE along the glass (m)",
               title=f"Fig. 10's headline against the lidar glass model's chosen numbers ({sweep['seeds']} seed(s))")


def write_glass_experiment(building: Building, out_dir: Path, *, seeds: int = 10, sweep_seeds: int = 1) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    result = run_glass_experiment(building, seeds=seeds)
    summary = result["summary"]
    fig, ax = plt.subplots(figsize=(9, 4))
    for mode, (_, _, label) in MODES.items():
        trace = result["runs"][mode][0]["trace"]
        ax.plot(trace["t"], trace["error"], label=label)
    trace = result["runs"]["bridge"][0]["trace"]
    glass = np.array(trace["glass"])
    t = np.array(trace["t"])
    if glass.any():
        ax.fill_between(t, 0, 1, where=glass, transform=ax.get_xaxis_transform(), color="tab:blue", alpha=0.08,
                        label="in the glass zone")
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("position error (m)")
    ax.set_title("Localization along the glass curtain wall (seed 0), CORRIDOR OUEST → CORRIDOR EST")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_dir / "glass_fig10.png", dpi=120)
    plt.close(fig)
    rows = ["| mode | RMSE glass (m) | RMSE elsewhere (m) | max error (m) | jumps > 0.5 m per seed | missions |",
            "|---|---|---|---|---|---|"]
    for mode, (_, _, label) in MODES.items():
        s = summary[mode]
        per = s["per_seed"]
        s["spread"] = {"rmse_glass_m": spread([r["rmse_glass_m"] for r in per if r["rmse_glass_m"] is not None]),
                       "rmse_elsewhere_m": spread([r["rmse_elsewhere_m"] for r in per]),
                       "jumps_over_0_5m": spread([r["jumps_over_0_5m"] for r in per])}
        rows.append(f"| {label} | {show(s['spread']['rmse_glass_m'], 3)} | {show(s['spread']['rmse_elsewhere_m'], 3)} | "
                    f"{s['max_error_m']:.2f} | {show(s['spread']['jumps_over_0_5m'], 1)} | "
                    f"{s['missions_succeeded']}/{s['seeds']} |")
    ratio = spread([b["rmse_glass_m"] / max(p["rmse_glass_m"], 1e-9) for p, b in
                    zip(summary["pf"]["per_seed"], summary["bridge"]["per_seed"])
                    if p["rmse_glass_m"] is not None and b["rmse_glass_m"] is not None])
    summary["bridge_to_pf_glass_ratio"] = ratio
    summary["bridge_to_naive_glass_ratio"] = spread([b / max(n, 1e-9) for n, b in _glass_pairs(summary)])
    summary["headline"] = [
        headline("Fig. 10: the bridge's error along the glass ÷ the filter's", _PAPER["bridge_ratio"],
                 show(ratio, 2), "yes: lower on every seed" if ratio["n"] and ratio["worst"] < 1 else
                 ("partly: lower on average, not on every seed" if ratio["n"] and ratio["mean"] < 1 else "no")),
        headline("Fig. 10: the filter alone's RMSE along the glass", _PAPER["filter_rmse"],
                 show(summary["pf"]["spread"]["rmse_glass_m"], 3, " m"), "not comparable: the paper gives no number")]
    text = ("## Localization near glass (paper Fig. 10)\n\n"
            f"Over {seeds} seeds per mode, mean [bootstrap 95 % interval], worst seed (N = seeds):\n\n"
            + "\n".join(rows) + f"\n\nThe bridge's RMSE along the glass ÷ the filter's, per seed: {show(ratio, 2)}. "
            + against_naive_text(summary) + "\n\n![error over time](glass_fig10.png)\n")
    if sweep_seeds:
        sweep = glass_sensitivity(building, seeds=min(sweep_seeds, seeds), base=result["runs"])
        summary["sensitivity"] = sweep
        _plot_sensitivity(sweep, out_dir / "glass_sensitivity.png")
        text += "\n" + _sensitivity_text(sweep) + "\n\n![the glass model's numbers swept](glass_sensitivity.png)\n"
    write_section(out_dir, "glass", text, summary, paper=PAPER)
    return summary


def _glass_pairs(summary: dict) -> list[tuple[float, float]]:
    """Per seed, the RMSE along the glass of the EKF fusing every pose and of the bridge."""
    return [(n["rmse_glass_m"], b["rmse_glass_m"]) for n, b in zip(summary["naive"]["per_seed"],
                                                                  summary["bridge"]["per_seed"], strict=True)
            if n["rmse_glass_m"] is not None and b["rmse_glass_m"] is not None]


def against_naive_text(summary: dict) -> str:
    """The bridge beside the EKF that fuses every pose (``summary``'s ``naive``, with its
    ``bridge_to_naive_glass_ratio``), per seed along the glass, and which is the lower there and elsewhere."""
    pairs, ratio = _glass_pairs(summary), summary["bridge_to_naive_glass_ratio"]
    naive_lower = sum(n < b for n, b in pairs)
    elsewhere = [float(np.mean([r["rmse_elsewhere_m"] for r in summary[mode]["per_seed"]])) for mode in ("bridge", "naive")]
    return (f"÷ the EKF fusing every pose's: {show(ratio, 2)}; that EKF is the lower of the two along the glass on "
            f"{naive_lower} of {len(pairs)} seeds"
            + (": the paper's reason to switch to dead reckoning there (a filter the panes fool) holds less when the "
               "filter is fooled less, as this one is (its likelihood field scores a beam from the surface it came "
               "in by), and the EKF counts each of its poses at 10 % of a fix" if naive_lower * 2 >= len(pairs) > 0
               else "")
            + ("; away from the glass the bridge is the lower" if elsewhere[0] < elsewhere[1] else
               "; away from the glass the EKF is the lower too") + ".")


def _sensitivity_text(sweep: dict) -> str:
    lines = ["### Sensitivity to the lidar's glass model (chosen, not measured)", "",
             f"Each number of `SensorSpec`'s glass model at a lower, the model's, and a higher value, the others kept; "
             f"the filter alone and the bridge, seed{'s 0–' + str(sweep['seeds'] - 1) if sweep['seeds'] > 1 else ' 0'} "
             "(RMSE along the glass, m; bridge ÷ filter; the filter's jumps > 0.5 m):", "",
             "| parameter | value | filter alone | bridge | ratio | filter's jumps | missions arrived |",
             "|---|---|---|---|---|---|---|"]
    broken = []
    for name in GLASS_SWEEP:
        for p in sweep[name]["points"]:
            mark = " (the model's)" if p["value"] == sweep[name]["default"] else ""
            lines.append(f"| `{name}` | {p['value']:g}{mark} | {p['pf_rmse_glass_m']:.3f} | {p['bridge_rmse_glass_m']:.3f} | "
                         f"{p['ratio']:.2f} | {p['pf_jumps']} | {p['arrived']}/{2 * sweep['seeds']} |")
            if p["ratio"] >= 1.0:
                broken.append(f"`{name}` = {p['value']:g}")
    lines += ["", ("The bridge stays below the filter along the glass at every value tried." if not broken else
                   "The bridge is *not* below the filter at " + ", ".join(broken) + ".")]
    return "\n".join(lines)
