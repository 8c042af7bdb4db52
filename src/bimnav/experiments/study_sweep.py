"""How Table 3's headline moves with each chosen number of the simulated operators
(:class:`~bimnav.experiments.study_sim.OperatorModel`): computed from the runs already made where a
formula says how (:func:`sensitivity`), driven again where it cannot (:func:`other_detour_rule`)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from bimnav.building import Building
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import plot_sweep, spread
from bimnav.experiments.study_sim import TASK, OperatorModel, operator_job, paired_difference, paired_runs

_PAPER = paper.section("study")
PAPER_DIFFERENCE_S = _PAPER["completion_difference_s"]["value"]  # Table 3, semantic − basic


def sensitivity(runs: list[dict], model: OperatorModel) -> dict:
    """How Table 3's headline (semantic − basic completion time; the paper: −47 s) moves with each
    chosen parameter of the operator model, computed from the runs already made (no new driving):

    - think time ×k: every decision's seconds scale by k (the same draws: uniform and gamma scale
      exactly), the robot's driving does not change: semantic − basic = k·Δthink + Δdrive, exact;
    - ``RETRY_P`` = r: a retry adds two decisions to a leg and moves the clicked point by some 0.4 m;
      in expectation r·5 legs·2 decisions·the operator's mean seconds (the point's move left out);
    - semantic slip s: a slip adds two decisions to a leg, in expectation s·5·2·the operator's mean;
    - ``NOTICE_HAZARD_P`` = p: each leg whose A* line crosses is noticed with probability p; both
      ways end at the same point, so in expectation a run's time mixes the legs' times: the recorded
      time plus (p − its noticed share)·(mean detoured − mean direct leg time, over the legs of all
      operators that crossed), and a run crosses unless every crossing leg is noticed."""
    pairs = paired_runs(runs)
    if not pairs:
        return {}
    legs = len(TASK.visit) + 1
    think = np.array([p["semantic"]["think_s"] - p["basic"]["think_s"] for p in pairs])
    drive = np.array([p["semantic"]["drive_s"] - p["basic"]["drive_s"] for p in pairs])
    mean_think = np.array([p["basic"]["think_mean_s"] for p in pairs])  # the same operator in both modes
    base = think + drive
    out: dict = {"operators": len(pairs), "paper_s": PAPER_DIFFERENCE_S}
    scales = [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0]
    out["think_scale"] = {"x": scales, "label": "think time (× the model's)",
                          "y": [spread(k * think + drive) for k in scales]}
    out["think_scale"]["break_even"] = float(-drive.mean() / think.mean()) if think.mean() < 0 else None
    retries = [0.0, 0.2, 0.35, 0.5, 0.75, 1.0]
    out["retry_p"] = {"x": retries, "label": "RETRY_P", "y": [spread(base - (r - model.retry_p) * legs * 2 * mean_think)
                                                           for r in retries]}
    slips = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0]
    out["semantic_slip_p"] = {"x": slips, "label": "semantic slip probability",
                              "y": [spread(base + (q - model.semantic_slip_p) * legs * 2 * mean_think) for q in slips]}
    crossing = [leg for p in pairs for leg in p["basic"]["legs"] if leg["crossed"]]
    noticed = [leg["think_s"] + leg["drive_s"] for leg in crossing if leg["noticed"]]
    direct = [leg["think_s"] + leg["drive_s"] for leg in crossing if not leg["noticed"]]
    notices = [0.0, 0.25, 0.5, 0.7, 0.9, 1.0]
    if noticed and direct:
        extra = float(np.mean(noticed) - np.mean(direct))
        per_run = [(sum(leg["crossed"] for leg in p["basic"]["legs"]),
                    sum(leg["noticed"] for leg in p["basic"]["legs"])) for p in pairs]
        out["notice_hazard_p"] = {
            "x": notices, "label": "NOTICE_HAZARD_P", "detour_extra_s": extra,
            "y": [spread(base - np.array([(q * k - n) * extra for k, n in per_run])) for q in notices],
            "crossing_runs": [float(np.mean([1 - q ** k for k, _ in per_run])) for q in notices]}
    return out


def other_detour_rule(building: Building, runs: list[dict], model: OperatorModel, operators: int) -> dict:
    """Table 3's headline with the other detour rule: every basic-mode run driven again by the same
    operator (the same seed) with it, beside the same semantic runs (a rule is not a number: it needs
    new driving, not a formula)."""
    other = "shortest" if model.detour == "route" else "route"
    alternative = dataclasses.replace(model, detour=other)
    jobs = [(str(building.source), "basic", participant, alternative) for participant in range(operators)]
    again = [run for run, _ in parallel.pmap(operator_job, jobs, label="basic runs with the other detour rule")]
    semantic = [r for r in runs if r["mode"] == "semantic"]
    out: dict = {"label": "the detour rule", "rules": [model.detour, other]}
    for rule, basic in ((model.detour, [r for r in runs if r["mode"] == "basic"]), (other, again)):
        out[rule] = {"difference_s": spread(paired_difference(semantic + basic, "completion_time_s"), worst="max"),
                     "basic_distance_m": spread([r["distance_m"] for r in basic]),
                     "basic_crossing_runs": float(np.mean([r["hazard_crossings"] > 0 for r in basic]))}
    return out


def sweep_section(sweep: dict) -> str:
    lines = [f"Semantic − basic completion time (s; mean [95 % interval] over {sweep['operators']} operators) as each "
             "parameter moves, the others at the model's values; the paper's is "
             f"{_minus(sweep['paper_s'])} s (semantic faster). Computed "
             "from the runs above, no new driving (see `study_sweep.sensitivity` for how each is exact or in "
             "expectation; at the model's own value an expectation need not equal the runs' own draws).", ""]
    for key in ("think_scale", "retry_p", "semantic_slip_p", "notice_hazard_p"):
        if key not in sweep:
            continue
        entry = sweep[key]
        holds = [x for x, y in zip(entry["x"], entry["y"]) if y["high"] < 0]
        cells = ", ".join(f"{x:g}: {y['mean']:+.0f} [{y['low']:+.0f}, {y['high']:+.0f}]"
                          for x, y in zip(entry["x"], entry["y"]))
        where = (f"semantic significantly faster (the paper's direction) from {min(holds):g}" if holds
                 else "semantic never significantly faster over this range")
        lines.append(f"- **{entry['label']}**: {cells} — {where}.")
    if "detour_rule" in sweep:
        d = sweep["detour_rule"]
        model_rule, other = d["rules"]
        said = []
        for rule in (model_rule, other):
            diff, mark = d[rule]["difference_s"], " (the model's)" if rule == model_rule else ""
            said.append(f"{_RULES[rule]}{mark}: {diff['mean']:+.0f} [{diff['low']:+.0f}, {diff['high']:+.0f}], basic "
                        f"runs {d[rule]['basic_distance_m']['mean']:.0f} m, {d[rule]['basic_crossing_runs']:.0%} "
                        "crossing the red room")
        neither = all(d[rule]["difference_s"]["high"] >= 0 for rule in d["rules"])
        lines.append(f"- **{d['label']}** (the basic runs driven again, the same operators and seeds): "
                     + "; ".join(said) + (" — semantic significantly faster with neither." if neither else "."))
    if sweep["think_scale"].get("break_even"):
        lines.append(f"- The two modes take the same time on average when every decision takes "
                     f"{sweep['think_scale']['break_even']:.1f}× the model's think time.")
    if "notice_hazard_p" in sweep:
        n = sweep["notice_hazard_p"]
        shares = ", ".join(f"p = {x:g}: {c:.0%}" for x, c in zip(n["x"], n["crossing_runs"]))
        lines.append(f"- A noticed crossing leg costs {n['detour_extra_s']:+.0f} s more than a direct one; basic-mode "
                     f"runs crossing the red room: {shares} (paper {_PAPER['basic_crossing_share']['shown']}).")
    return "\n".join(lines)


_RULES = {"route": "points in the semantic route's rooms", "shortest": "points along the shortest way round"}


def plot_study_sweep(sweep: dict, path: Path) -> None:
    panels = [{"label": sweep[key]["label"], "title": sweep[key]["label"], "x": sweep[key]["x"],
               "series": [{"label": "semantic − basic, mean", "y": [y["mean"] for y in sweep[key]["y"]],
                           "low": [y["low"] for y in sweep[key]["y"]], "high": [y["high"] for y in sweep[key]["y"]]}]}
              for key in ("think_scale", "retry_p", "semantic_slip_p", "notice_hazard_p") if key in sweep]
    plot_sweep(panels, path, ylabel="completion time, semantic − basic (s)",
               title=f"Table 3's headline against the operator model's chosen parameters ({sweep['operators']} operators)",
               hlines=[(0.0, "_nolegend_", {"color": "0.3", "lw": 0.8}),
                       (sweep["paper_s"], f"the paper ({_minus(sweep['paper_s'])} s)", {"color": "tab:green", "ls": "--"})])


def _minus(value: float) -> str:
    return f"{value:g}".replace("-", "−")
