"""``bimnav experiment study``: paper Tables 2–3 with the simulated operators of
:mod:`.study_sim` (scripted models, not people), the log analysed as a real study's, what each mode's
time goes into, and how the headline moves with the operator model (:mod:`.study_sweep`)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from bimnav.app.sanitize import markdown_text as md
from bimnav.app.services.study import StudyLog, analyze, format_tables, read_log
from bimnav.building import Building
from bimnav.experiments import paper, parallel, study_sim
from bimnav.experiments.report import demo_model, headline, show, spread, write_section
from bimnav.experiments.study_sim import (
    NOTICE_HAZARD_P,
    RETRY_P,
    OperatorModel,
    operator_job,
    paired_difference,
    paired_runs,
    route_lengths,
)
from bimnav.experiments.study_sweep import other_detour_rule, plot_study_sweep, sensitivity, sweep_section

_PAPER = paper.section("study")
PAPER = _PAPER["text"]


def run_study_experiment(out_dir: Path, *, operators: int = 8, model: OperatorModel | None = None) -> dict:
    """``bimnav experiment study``: ``operators`` simulated operators, each in both modes; the click log
    (``study_simulated.csv``), Tables 2–3 from it, the section, its figures and summary.json."""
    model = model or OperatorModel(notice_hazard_p=NOTICE_HAZARD_P, retry_p=RETRY_P)
    building = demo_model(out_dir)
    runs = _operators(building, model, operators, out_dir / "study_simulated.csv")
    analysis = analyze(read_log(out_dir / "study_simulated.csv"))  # as `bimnav study analyze` reads it
    summary = _summary(building, runs, analysis, model, operators)
    gaps = _gaps(summary)
    summary["headline"] = _headline(summary, runs, gaps)
    text = _section(summary, model, gaps)
    sweep = summary["sensitivity"]
    if sweep:
        text += ["", "### Sensitivity of Table 3 to the operator model", "", sweep_section(sweep), "",
                 "![how semantic − basic completion time moves with each chosen parameter](study_sensitivity.png)"]
        plot_study_sweep(sweep, out_dir / "study_sensitivity.png")
    _plot(analysis, runs, out_dir / "study_tables.png")
    return write_section(out_dir, "study", "\n".join(text), summary, paper=PAPER)


def _operators(building: Building, model: OperatorModel, operators: int, log_path: Path) -> list[dict]:
    """Every operator's two runs (the order of the modes alternating), their clicks logged at ``log_path``
    in the order one process logs them."""
    log = StudyLog()
    jobs = [(str(building.source), mode, participant, model) for participant in range(operators)
            for mode in (("semantic", "basic") if participant % 2 else ("basic", "semantic"))]
    runs = []
    for run, logged in parallel.pmap(operator_job, jobs, label="operators' runs"):
        runs.append(run)
        log.rows.extend(logged)
    log_path.write_text(log.csv())
    return runs


def _summary(building: Building, runs: list[dict], analysis: dict, model: OperatorModel, operators: int) -> dict:
    """What summary.json keeps: the analysis, the paired differences with their spread, where each mode's
    time goes, the legs' lengths, the sensitivity sweep and the runs."""
    modes = ("basic", "semantic")
    crossed = {m: float(np.mean([r["hazard_crossings"] > 0 for r in runs if r["mode"] == m])) for m in modes}
    unfinished = {m: [f"{r['participant']}: {'; '.join(r['failed_legs'])}" for r in runs if r["mode"] == m
                      and not r["finished"]] for m in modes}
    pairs = paired_runs(runs)
    ratio = spread([(p["basic"]["clicks"] / p["basic"]["completion_time_s"])
                    / (p["semantic"]["clicks"] / p["semantic"]["completion_time_s"]) for p in pairs], worst="min")
    parts = {m: {k: spread([p[m][k] for p in pairs]) for k in ("think_s", "drive_s", "distance_m", "clicks")}
             for m in modes}
    for m in parts:
        parts[m]["speed_mps"] = spread([p[m]["distance_m"] / p[m]["drive_s"] for p in pairs], worst="min")
    legs = route_lengths(building)
    sweep = sensitivity(runs, model)
    if sweep:
        sweep["detour_rule"] = other_detour_rule(building, runs, model, operators)
    return {"operators": operators, "simulated": True, "analysis": analysis, "runs_crossing_hazard": crossed,
            "unfinished_runs": {m: len(v) for m, v in unfinished.items()}, "unfinished": unfinished,
            "operator_model": {k: getattr(model, k) for k in model.__dataclass_fields__},
            "completion_difference_s": spread(paired_difference(runs, "completion_time_s"), worst="max"),
            "area_difference_m2": spread(paired_difference(runs, "explored_area_m2"), worst="min"),
            "clicks_per_minute_ratio": ratio, "where_the_time_goes": parts, "route_lengths": legs,
            "sensitivity": sweep, "runs": [{k: v for k, v in r.items() if k != "legs"} for r in runs]}


def _gaps(summary: dict) -> dict[str, float]:
    """Semantic − basic per operator, on average: metres driven, seconds driving, and basic − semantic
    seconds deciding (0 where no operator finished both runs)."""
    parts, paired = summary["where_the_time_goes"], summary["completion_difference_s"]["n"]

    def gap(key: str, first: str = "semantic", second: str = "basic") -> float:
        return parts[first][key]["mean"] - parts[second][key]["mean"] if paired else 0.0

    return {"extra_m": gap("distance_m"), "think_gap": gap("think_s", "basic", "semantic"), "drive_gap": gap("drive_s")}


def _headline(summary: dict, runs: list[dict], gaps: dict[str, float]) -> list[dict]:
    """The report's first-table rows: Tables 2–3 and the crossings, the paper's beside ours."""
    time_diff, area_diff = summary["completion_difference_s"], summary["area_difference_m2"]
    ratio, crossed, operators = summary["clicks_per_minute_ratio"], summary["runs_crossing_hazard"], summary["operators"]
    crossing = spread([float(r["hazard_crossings"] > 0) for r in runs if r["mode"] == "basic"], worst="max")
    target = {k: _PAPER[k]["value"] for k in ("clicks_per_minute_ratio", "completion_difference_s",
                                                "area_difference_m2", "basic_crossing_share", "semantic_crossing_share")}
    shown = {k: _PAPER[k]["shown"] for k in target}
    semantic_slower = time_diff["n"] and time_diff["low"] > 0
    return [
        headline("Table 2: basic ÷ semantic clicks per minute", shown["clicks_per_minute_ratio"], show(ratio, 2, "×"),
                 _agree(target["clicks_per_minute_ratio"], ratio,
                        "partly: more clicks per minute in the basic mode, not the paper's ratio")),
        headline("Table 3: completion time, semantic − basic", shown["completion_difference_s"],
                 show(time_diff, 1, " s"),
                 "yes" if time_diff["n"] and time_diff["low"] <= target["completion_difference_s"] <= time_diff["high"]
                 else f"no: semantic slower — the semantic route drives {gaps['extra_m']:.0f} m more "
                 f"({gaps['drive_gap']:.0f} s), its fewer clicks save {gaps['think_gap']:.0f} s" if semantic_slower
                 else "no"),
        headline("Table 3: explored area, semantic − basic", shown["area_difference_m2"], show(area_diff, 1, " m²"),
                 "yes" if area_diff["n"] and area_diff["low"] > 0
                 and area_diff["low"] <= target["area_difference_m2"] <= area_diff["high"]
                 else ("partly: more, but the interval includes 0 (not significant)" if area_diff["n"]
                       and area_diff["mean"] > 0 and area_diff["low"] <= 0 else "no")),
        headline("basic-mode runs that crossed the red room", shown["basic_crossing_share"], show(crossing, 2),
                 "yes, within a wide interval; the chosen NOTICE_HAZARD_P sets it (see the sweep)"
                 if crossing["n"] and crossing["low"] <= target["basic_crossing_share"] <= crossing["high"]
                 else "no: the chosen NOTICE_HAZARD_P sets it (see the sweep)"),
        headline("semantic-mode runs that crossed the red room", shown["semantic_crossing_share"],
                 f"{crossed['semantic']:.0%} (N = {operators})",
                 "yes" if crossed["semantic"] == target["semantic_crossing_share"] else "no"),
    ]


def _section(summary: dict, model: OperatorModel, gaps: dict[str, float]) -> list[str]:
    """The section's Markdown lines, up to its sensitivity sweep."""
    time_diff, area_diff, crossed = (summary[k] for k in ("completion_difference_s", "area_difference_m2",
                                                          "runs_crossing_hazard"))
    unfinished = summary["unfinished"]
    return ["## The user study with simulated operators (paper Tables 2–3)", "",
            "**These are scripted operator models, not people.** "
            + (study_sim.__doc__ or "").split("\n\n")[1].replace("\n", " "), "",
            _verdict(time_diff, area_diff), "",
            f"{summary['operators']} simulated operators, each in both modes (order alternating); intervals are "
            "bootstrap 95 % intervals of the mean over the operators who finished both runs, *worst* the worst "
            "operator. The click log is `study_simulated.csv`; `bimnav study analyze study_simulated.csv` prints the "
            "same tables.", "",
            "**The operator model's chosen parameters** (none measured on people):", "",
            *[f"- {line}" for line in model.disclosed()], "",
            f"Runs not finished (a leg failed or timed out; logged without a completion time, left out of Table 3): "
            f"basic {len(unfinished['basic'])}, semantic {len(unfinished['semantic'])}"
            + "".join(f"\n- {m}: {md(u, max_chars=600)}" for m in unfinished for u in unfinished[m]), "",
            *_fenced(format_tables(summary["analysis"])), "",
            f"Completion time, semantic − basic: {show(time_diff, 1, ' s')}; explored area, semantic − basic: "
            f"{show(area_diff, 1, ' m²')}.",
            f"Runs whose path crossed HALL CENTRAL: basic {crossed['basic']:.0%}, semantic {crossed['semantic']:.0%}.",
            "", *_why_slower(summary, gaps), "",
            "![clicks per minute, and each operator's two runs](study_tables.png)"]


def _why_slower(summary: dict, gaps: dict[str, float]) -> list[str]:
    """Where each mode's time goes, the legs planned room to room, and what the model leaves out."""
    parts, legs = summary["where_the_time_goes"], summary["route_lengths"]
    speeds = {m: parts[m]["speed_mps"]["mean"] or 0.0 for m in parts}
    rows = ["| mode | clicks | deciding (s) | driving (s) | distance (m) | mean speed (m/s) |", "|---|---|---|---|---|---|"]
    for m in ("basic", "semantic"):
        rows.append(f"| {m} | " + " | ".join(show(parts[m][k], d) for k, d in (("clicks", 1), ("think_s", 1),
                    ("drive_s", 1), ("distance_m", 1), ("speed_mps", 3))) + " |")
    leg_rows = ["| leg | semantic route (m) | A* (m) | A* crosses HALL CENTRAL | A* keeping out (m) |", "|---|---|---|---|---|"]
    leg_rows += [f"| {md(leg['leg'], max_chars=250)} | {leg['semantic_m']:.1f} | {leg['astar_m']:.1f} | "
                 f"{'yes' if leg['astar_crosses'] else 'no'} | {leg['astar_keepout_m']:.1f} |" for leg in legs]
    total = {k: sum(leg[k] for leg in legs) for k in ("semantic_m", "astar_m", "astar_keepout_m")}
    return ["### Why the simulated semantic mode is slower", "",
            "Where each mode's time goes (per operator, mean [95 % interval], worst):", "", *rows, "",
            f"The robot's mean speed is {speeds['basic']:.2f} m/s in the basic mode and {speeds['semantic']:.2f} m/s in "
            f"the semantic mode, so speed does not explain it; the semantic runs are longer because the semantic route "
            f"is: {gaps['extra_m']:+.0f} m a run on average, {gaps['drive_gap']:+.0f} s of driving, against "
            f"{gaps['think_gap']:.0f} s fewer spent deciding. Each leg planned from room to room (HALL CENTRAL "
            "flagged):", "", *leg_rows, "",
            f"Over the task the semantic route is {total['semantic_m']:.0f} m, plain A* {total['astar_m']:.0f} m, and "
            f"the shortest A* path that keeps out of HALL CENTRAL {total['astar_keepout_m']:.0f} m: of the semantic "
            f"route's {total['semantic_m'] - total['astar_m']:.0f} m over A*, "
            f"{total['astar_keepout_m'] - total['astar_m']:.0f} m are the price of keeping out and "
            f"{total['semantic_m'] - total['astar_keepout_m']:.0f} m the room route's own (it goes room centre to door "
            "to room centre, not the shortest way). A basic-mode operator who does not notice the red room drives "
            "straight through it, and one who does follows the semantic route's rooms (the model's choice), so the "
            "basic runs are shorter by the legs they cross on. The paper's people took longer in the basic mode; "
            "the costs our model leaves out (reading the map, aiming the pointer at a point, second thoughts) "
            "would fall more on the basic mode, which takes more clicks a leg: the think-time sweep below shows "
            "how large they would have to be."]


def _fenced(text: str) -> list[str]:
    """``text`` as a Markdown code block whose fence no backtick run inside it can close."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return [fence, text, fence]


def _agree(paper: float, ours: dict, otherwise: str) -> str:
    """"yes" where the paper's value lies in our interval, else ``otherwise``."""
    if not ours["n"]:
        return "no runs"
    return "yes" if ours["low"] <= paper <= ours["high"] else otherwise


def _verdict(time_diff: dict, area_diff: dict) -> str:
    if not time_diff["n"]:
        return "**No operator finished both runs.**"
    paper_s, paper_m2 = _PAPER["completion_difference_s"]["value"], _PAPER["area_difference_m2"]["value"]
    said = []
    if time_diff["low"] > 0:
        said.append(f"the semantic mode is *slower* than the basic mode ({time_diff['mean']:+.1f} s, 95 % interval "
                    f"{time_diff['low']:+.1f} to {time_diff['high']:+.1f} s), the opposite of the paper (basic "
                    f"{-paper_s:g} s slower)")
    elif not time_diff["low"] <= paper_s <= time_diff["high"]:
        said.append(f"the completion-time difference ({time_diff['mean']:+.1f} s) is not the paper's {_signed(paper_s)} s")
    if area_diff["low"] <= 0:
        said.append(f"the area gain ({area_diff['mean']:+.1f} m²) is not significant (its interval includes 0; "
                    f"the paper's {_signed(paper_m2, plus=True)} m² is)")
    if not said:
        return "**These results agree with the paper's Table 3.**"
    return "**Where this differs from the paper:** " + "; ".join(said) + "."


def _signed(value: float, *, plus: bool = False) -> str:
    """``value`` as the report prints the paper's differences: a true minus sign, a plus where asked."""
    return (f"{value:+g}" if plus else f"{value:g}").replace("-", "−")


def _plot(analysis: dict, runs: list[dict], path: Path) -> None:
    """Table 2 as bars (clicks per minute by type, mean ± sd), and Table 3 as each simulated
    operator's two completion times, a run that crossed the red room marked red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = ("basic", "semantic")
    table2 = analysis["table2_clicks_per_minute"]
    kinds = [k for k in table2["basic"] if any(table2[m][k]["mean"] > 0 for m in modes)]
    fig, (clicks, times) = plt.subplots(1, 2, figsize=(11, 4))
    x = np.arange(len(kinds))
    for i, mode in enumerate(modes):
        clicks.bar(x + (i - 0.5) * 0.4, [table2[mode][k]["mean"] for k in kinds], 0.4,
                   yerr=[table2[mode][k]["sd"] for k in kinds], capsize=3, label=f"{mode} mode")
    clicks.set_xticks(x, [k.replace("_", " ") for k in kinds], rotation=20)
    clicks.set_ylabel("clicks per minute")
    clicks.set_title("Table 2: clicks per minute (simulated operators)")
    clicks.legend()
    for participant in sorted({r["participant"] for r in runs}):
        pair = {r["mode"]: r for r in runs if r["participant"] == participant}
        if set(pair) != set(modes):
            continue
        minutes = [pair[m]["completion_time_s"] / 60 for m in modes]
        times.plot([0, 1], minutes, color="0.6", zorder=1)
        for j, mode in enumerate(modes):
            crossed = pair[mode]["hazard_crossings"] > 0
            times.scatter(j, minutes[j], color="tab:red" if crossed else "tab:blue", zorder=2)
    times.scatter([], [], color="tab:red", label="crossed the red room")
    times.scatter([], [], color="tab:blue", label="kept out")
    times.set_xticks([0, 1], [f"{m} mode" for m in modes])
    times.set_xlim(-0.4, 1.4)
    times.set_ylabel("completion time (min)")
    times.set_title("Table 3: each operator's two runs")
    times.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
