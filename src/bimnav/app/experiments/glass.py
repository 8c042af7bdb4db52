"""Paper Fig. 10, in the digital twin: localization along the glass curtain wall.

The demo building's CORRIDOR SUD runs along a glass curtain wall; with HALL CENTRAL and CORRIDOR
NORD flagged as construction zones, every mission from CORRIDOR OUEST to CORRIDOR EST takes it.
Four ways of steering — the particle filter alone, an EKF fusing every particle-filter pose, the
BIM-aware bridge (in glass zones it fuses the filter's poses at a tenth of their weight and only
through the jump gate), and the paper's switch (pure dead reckoning in glass zones) — each over
several seeds, scored against the simulator's truth: RMSE in the glass zone and elsewhere, the
largest error, estimate jumps of more than 0.5 m in one control period, missions that arrived.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bimnav.app.experiments.report import write_section
from bimnav.building import Building
from bimnav.geometry import Pose2D
from bimnav.localization import LocalizedPose
from bimnav.navigation import MissionRuntime, Site
from bimnav.sim import Simulator, demo_world

# summary key → (LocalizedPose mode, glass_trust, label)
MODES = {
    "pf": ("pf", 0.0, "particle filter alone"),
    "naive": ("naive", 0.0, "EKF fusing every pose"),
    "bridge": ("bridge", 0.1, "BIM-aware bridge"),
    "bridge_dead_reckoning": ("bridge", 0.0, "the paper's switch: dead reckoning in glass"),
}
START = Pose2D(2.0, 12.0, 0.0)
CLOSED_ROUTES = ("HALL CENTRAL", "CORRIDOR NORD")
PAPER = ("Fig. 10 (the paper, the real robot along a glass wall): AMCL's error grows along the glass, "
         "and the BIM-aware bridge, switched at the corner before the wall, keeps it low. The paper plots "
         "the two traces and gives no RMSE. In our twin the same happens: the filter alone (Nav2's defaults) "
         "is pulled by the panes' spurious returns and jumps, while the bridge runs on calibrated dead "
         "reckoning there and fuses the filter only weakly and through the jump gate. The paper's pure switch "
         "drifts over the 26 m corridor more than the gated bridge does.")


def glass_mission(building: Building, mode: str, seed: int) -> dict:
    """One mission on the estimated pose, ``mode`` a key of :data:`MODES`; the error trace and its scores."""
    site = Site(building)
    for name in CLOSED_ROUTES:
        site.set_hazard(name)
    grid = site.grid()
    simulator = Simulator(demo_world(building, grid), START, seed=seed)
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

    runtime.move("CORRIDOR EST")
    report = runtime.run(max_time_s=300, on_tick=record)
    errors, glass = np.array(trace["error"]), np.array(trace["glass"])
    return {
        "mode": mode, "seed": seed, "outcome": report.outcome.value,
        "rmse_glass_m": float(np.sqrt(np.mean(errors[glass] ** 2))) if glass.any() else None,
        "rmse_elsewhere_m": float(np.sqrt(np.mean(errors[~glass] ** 2))),
        "max_error_m": float(errors.max()), "jumps_over_0_5m": int(jumps[0]),
        "rejected_poses": pose.rejected, "kidnaps": pose.kidnaps, "trace": trace,
    }


def run_glass_experiment(building: Building, *, seeds: int = 10) -> dict:
    runs = {mode: [glass_mission(building, mode, seed) for seed in range(seeds)] for mode in MODES}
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


def write_glass_experiment(building: Building, out_dir: Path, *, seeds: int = 10) -> dict:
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
    rows = ["| mode | RMSE glass (m) | RMSE elsewhere (m) | max error (m) | jumps > 0.5 m | missions |",
            "|---|---|---|---|---|---|"]
    for mode, (_, _, label) in MODES.items():
        s = summary[mode]
        rows.append(f"| {label} | {s['rmse_glass_m']:.3f} | {s['rmse_elsewhere_m']:.3f} | {s['max_error_m']:.2f} | "
                    f"{s['jumps_over_0_5m']} | {s['missions_succeeded']}/{s['seeds']} |")
    write_section(out_dir, "glass", "## Localization near glass (paper Fig. 10)\n\n" + "\n".join(rows)
                  + "\n\n![error over time](glass_fig10.png)\n", summary, paper=PAPER)
    return summary
