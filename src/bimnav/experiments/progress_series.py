"""Progress against the schedule, week after week: the scheduled demo's build series (``bimnav demo-building
--build-series``, weeks 2 to 9; in week 1 four of the five exterior walls are not yet up and the twin cannot
line the storey up) surveyed in the twin with bridge localization, one site state per seed, each week's
progress (``bimnav progress``, on that week's Friday at 17:00) scored against the series' ``truth.json``.

Each element's verdict is scored among the elements a survey judges (walls, partitions, columns, mullions:
not glass, not doors) and saw (``built`` or ``not_built``; ``not_observed`` is counted apart, as the share
of the judged elements seen, and never as either): a state's precision is the share of the elements said to
be in it that the week's file has so, its recall the share of the elements seen that the file has so that
were said so. A task's % complete error is its distance in points from the truth's % complete on the same
definition (:mod:`bimnav.building.progress_basis`): the length built of every element of the task a survey
measures (opaque walls, partitions, columns), observed or not, over their length, as the week's file has them;
apart, its distance from the truth's share of the very elements it saw (what the survey's verdicts alone make
of it), and from the share of all the task's elements built, by count (glass, doors and mullions too: what a
lidar does not measure). Each figure is given over the seeds
(mean, 95 % bootstrap interval of the mean, worst seed).
"""

from __future__ import annotations

import json
import sys
from datetime import datetime
from pathlib import Path
from typing import Any

from bimnav.app.services.progress import progress
from bimnav.app.services.survey import SurveyRequest, run_survey
from bimnav.building.progress_basis import percent_built
from bimnav.experiments import paper, parallel, progress_office
from bimnav.experiments.progress_office import survey_office, write_office_case
from bimnav.experiments.report import OFFICE_A, find_model, show, spread, write_section
from bimnav.ifc import load_building
from bimnav.ifc.demo_schedule import TRUTH, write_build_series, write_scheduled_demo
from bimnav.navigation import SiteStore
from bimnav.navigation.element_state import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED

FIRST_WEEK, WEEKS = 2, 9  # week 1 cannot be surveyed in the twin (see above)
WITHIN_POINTS = 5.0  # the bound on a task's % complete error
PAPER = paper.section("build_progress")["text"]


def score_week(truth: dict, report: dict, record: dict) -> dict:
    """One survey's verdicts and tasks (``report``: :func:`~bimnav.app.services.progress.progress` of the
    run whose ``record`` it is) against its week's ``truth`` (a week of ``truth.json``)."""
    expected = {e["id"]: e["state"] for e in truth["elements"]}
    judged = [e for e in report["elements"] if e["state"] != NOT_JUDGED]
    seen = [e for e in judged if e["state"] != NOT_OBSERVED]
    counts = {f"{said}->{true}": sum(e["state"] == said and expected[e["id"]] == true for e in seen)
              for said in (BUILT, NOT_BUILT) for true in (BUILT, NOT_BUILT)}
    count_percent = {t["id"]: t["percent_complete"] for t in truth["tasks"]}
    lengths = {e["id"]: e["length_m"] for e in report["elements"] if e.get("length_m")}
    members = {e["id"]: e for e in report["elements"]}
    states = {e: s for e, s in expected.items() if e in members}
    tasks = []
    for task in report["tasks"]:
        if task["percent_complete"] is None:
            continue
        mine = [e for e, m in members.items() if _in_task(m, task["id"], report)]
        exact = percent_built(mine, states, lengths).percent  # every measured element, as its file has it
        looked = [e for e in mine if e in lengths and members[e]["state"] in (BUILT, NOT_BUILT)]
        share = percent_built(looked, states, lengths).percent
        if exact is None or share is None:  # none of its measured elements seen: no % to score
            continue
        tasks.append({"id": task["id"], "identification": task["identification"],
                      "percent_complete": task["percent_complete"], "truth": round(exact, 3), "basis": task["basis"],
                      "error": abs(task["percent_complete"] - exact), "error_judged": abs(task["percent_complete"] - share),
                      "error_count": abs(task["percent_complete"] - count_percent[task["id"]])})
    observed = {}  # per kind and true state: [seen, judged]
    for family in ("wall", "mullion"):
        for true in (BUILT, NOT_BUILT):
            group = [e for e in judged if _family(e) == family and expected[e["id"]] == true]
            observed[f"{family}/{true}"] = [sum(e["state"] != NOT_OBSERVED for e in group), len(group)]
    return {"week": truth["week"], "judged": len(judged), "seen": len(seen), "counts": counts, "tasks": tasks,
            "observed": observed,
            "wrong": [{"id": e["id"], "class": e["class"], "said": e["state"], "truth": expected[e["id"]]}
                      for e in seen if e["state"] != expected[e["id"]]]}


def _family(element: dict) -> str:
    """A curtain wall's mullion, which a survey sees built or not at all, or a wall or column."""
    return "mullion" if element["class"] == "IfcMember" else "wall"


def _in_task(element: dict, task_id: str, report: dict) -> bool:
    """Whether ``element`` is built by ``task_id`` or one of its subtasks (the report's tasks name their parent)."""
    parents = {t["id"]: t["parent"] for t in report["tasks"]}
    task: str | None = element["task"]
    while task is not None:
        if task == task_id:
            return True
        task = parents.get(task)
    return False


def rates(weeks: list[dict]) -> dict:
    """Precision and recall of each state, the share of judged elements seen, and the tasks' errors, pooled
    over ``weeks`` (:func:`score_week`'s). A state never said has a precision of 1; none to find, a recall of 1."""
    total = {key: sum(w["counts"][key] for w in weeks) for key in weeks[0]["counts"]}

    def ratio(num: int, den: int) -> float:
        return num / den if den else 1.0

    tasks = [t for w in weeks for t in w["tasks"]]
    return {
        "precision_built": ratio(total["built->built"], total["built->built"] + total["built->not_built"]),
        "recall_built": ratio(total["built->built"], total["built->built"] + total["not_built->built"]),
        "precision_not_built": ratio(total["not_built->not_built"],
                                     total["not_built->not_built"] + total["not_built->built"]),
        "recall_not_built": ratio(total["not_built->not_built"],
                                  total["not_built->not_built"] + total["built->not_built"]),
        "seen_share": ratio(sum(w["seen"] for w in weeks), sum(w["judged"] for w in weeks)),
        "verdicts": sum(w["seen"] for w in weeks), "judged": sum(w["judged"] for w in weeks),
        "tasks": len(tasks), "tasks_within": sum(t["error"] <= WITHIN_POINTS for t in tasks),
        "max_task_error": max((t["error"] for t in tasks), default=0.0),
        "max_task_error_judged": max((t["error_judged"] for t in tasks), default=0.0),
        "max_task_error_count": max((t["error_count"] for t in tasks), default=0.0),
        "observed": {key: [sum(w["observed"][key][i] for w in weeks) for i in (0, 1)] for key in weeks[0]["observed"]},
    }


def survey_weeks(design_path: Path, series_dir: Path, *, seed: int, weeks: tuple[int, ...] | None = None,
                 label: str = "") -> list[dict]:
    """Survey each week of the series in ``series_dir`` (``weeks``: default every one from week 2) in one site
    state made afresh (``series_dir/site-<seed>.db``), and score each week's progress; a week's score with
    its survey's outcome and its report's tasks."""
    design = load_building(design_path)
    truth = {w["week"]: w for w in json.loads((series_dir / TRUTH).read_text(encoding="utf-8"))["weeks"]}
    weeks = weeks or tuple(w for w in sorted(truth) if w >= FIRST_WEEK)
    state = series_dir / f"site-{seed}.db"
    state.unlink(missing_ok=True)
    scores = []
    for week in weeks:
        result = run_survey(design, SurveyRequest(world=load_building(series_dir / truth[week]["file"]), seed=seed,
                                                  state=state))
        store = SiteStore(state)
        try:
            runs = store.survey_runs()
        finally:
            store.close()
        run = next(r for r in runs if r["run"] == result.run)
        report = progress(design, run, datetime.fromisoformat(truth[week]["date"]), runs)
        scores.append(score_week(truth[week], report, run["record"]) | {
            "outcome": result.outcome, "collisions": result.collisions,
            "report_tasks": [{k: t[k] for k in ("id", "identification", "percent_complete", "planned_percent")}
                             for t in report["tasks"]]})
        if label:
            print(f"      {label}: week {week} {result.outcome}", file=sys.stderr, flush=True)
    return scores


def _one(job: tuple[Path, Path, int]) -> list[dict]:
    design, series, seed = job
    return survey_weeks(design, series, seed=seed, label=f"seed {seed}")


def run_build_progress_experiment(out_dir: Path, *, seeds: tuple[int, ...] = (0, 1, 2, 3, 4),
                                  weeks: int = WEEKS, office_a: Path | None = None) -> dict:
    """The build series surveyed week after week for every seed of ``seeds`` and scored into ``out_dir``
    (``progress.md``, ``summary.json``, ``summary.csv``, ``verdicts.png``, ``tasks.png``); then, where
    ``office_a`` (default: found in ../shared/ifc) is there, Office_A's case
    (:mod:`bimnav.experiments.progress_office`) for each seed."""
    out_dir.mkdir(parents=True, exist_ok=True)
    design = write_scheduled_demo(out_dir / "design.ifc")
    series = out_dir / "weeks"
    write_build_series(series, weeks)
    truth = json.loads((series / TRUTH).read_text(encoding="utf-8"))
    results = parallel.pmap(_one, [(design, series, seed) for seed in seeds], label="series surveyed")
    summary = write_progress_section(out_dir, dict(zip(seeds, results)), truth)
    office_a = office_a or find_model(OFFICE_A)
    if office_a is None or not office_a.exists():
        return summary
    office, site, _ = write_office_case(office_a, out_dir / "office_a")
    cases = parallel.pmap(_office, [(office, site, seed) for seed in seeds], label="Office_A surveyed")
    summary["office_a"] = cases
    write_office_table(out_dir, cases)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def write_office_table(out_dir: Path, cases: list[dict]) -> None:
    """Office_A's ``cases`` (:func:`~bimnav.experiments.progress_office.survey_office`'s, a seed each) as a
    table at the end of ``out_dir``/progress.md."""
    rows = "\n".join(f"| {c['seed']} | {c['outcome']} | {c['counts'].get('built->built', 0)} | "
                     f"{c['counts'].get('not_built->not_built', 0)} | {c['counts'].get('built->not_built', 0)} | "
                     f"{c['counts'].get('not_built->built', 0)} | {c['counts'].get('not_observed->built', 0)} / "
                     f"{c['counts'].get('not_observed->not_built', 0)} | {_office_tasks(c)} | {', '.join(c['behind'])} |"
                     for c in cases)
    with (out_dir / "progress.md").open("a", encoding="utf-8") as stream:
        stream.write("\n## Office_A\n\n" + (progress_office.__doc__ or "") + "\n\n| seed | outcome | built, seen built | "
                     "not built, said not built | not built, seen built | built, said not built | not observed "
                     f"(built / not built) | tasks' % within {WITHIN_POINTS:.0f} points (largest error) | tasks behind |\n"
                     "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n" + rows + "\n")


def _office_tasks(case: dict) -> str:
    """How many of a case's measured tasks are within the bound of their truth, of how many, and the largest error."""
    errors = [t["error"] for t in case.get("tasks", []) if t.get("error") is not None]
    return f"{sum(e <= WITHIN_POINTS for e in errors)}/{len(errors)} ({max(errors, default=0.0):.1f})"


def _office(job: tuple[Path, Path, int]) -> dict:
    office, site, seed = job
    return survey_office(office, site, seed=seed)


def write_progress_section(out_dir: Path, scores: dict[int, list[dict]], truth: dict) -> dict:
    """The section of the weeks' ``scores`` (:func:`survey_weeks`' of each seed) against the series'
    ``truth`` (``truth.json``): its table and figures over the seeds, into ``out_dir``; the summary."""
    by_seed: dict[int, dict[str, Any]] = {seed: {"rates": rates(weeks), "weeks": weeks}
                                          for seed, weeks in scores.items()}
    figures = {key: spread([s["rates"][key] for s in by_seed.values()], worst=worst) for key, worst in (
        ("precision_built", "min"), ("recall_built", "min"), ("precision_not_built", "min"),
        ("recall_not_built", "min"), ("seen_share", "min"), ("max_task_error", "max"),
        ("max_task_error_judged", "max"), ("max_task_error_count", "max"))}
    figures["tasks_within_share"] = spread([s["rates"]["tasks_within"] / max(1, s["rates"]["tasks"])
                                            for s in by_seed.values()], worst="min")
    summary = {"seeds": by_seed, "figures": figures,
               "verdicts": sum(s["rates"]["verdicts"] for s in by_seed.values()),
               "wrong": sum(len(w["wrong"]) for s in by_seed.values() for w in s["weeks"]),
               "collisions": sum(w["collisions"] for s in by_seed.values() for w in s["weeks"])}
    _write_csv(by_seed, out_dir / "summary.csv")
    _plot_verdicts(by_seed, out_dir / "verdicts.png")
    _plot_tasks(by_seed, truth, out_dir / "tasks.png")
    return write_section(out_dir, "progress", _markdown(summary, by_seed), summary, paper=PAPER)


_ROWS = (("precision, said built", "precision_built", 3), ("recall, built", "recall_built", 3),
         ("precision, said not built", "precision_not_built", 3), ("recall, not built", "recall_not_built", 3),
         ("judged elements seen (share)", "seen_share", 3),
         (f"tasks' % within {WITHIN_POINTS:.0f} points of the truth (share)", "tasks_within_share", 3),
         ("largest task % error against the truth (points)", "max_task_error", 1),
         ("largest task % error against the truth of the elements observed (points)", "max_task_error_judged", 1),
         ("largest task % distance from the share of all its elements built, by count (points)",
          "max_task_error_count", 1))


def _markdown(summary: dict, by_seed: dict) -> str:
    figures = summary["figures"]
    table = "\n".join(f"| {what} | {show(figures[key], digits)} |" for what, key, digits in _ROWS)
    seeds = "\n".join(
        f"| {seed} | {s['rates']['verdicts']}/{s['rates']['judged']} | {s['rates']['precision_built']:.3f} | "
        f"{s['rates']['recall_built']:.3f} | {s['rates']['precision_not_built']:.3f} | "
        f"{s['rates']['recall_not_built']:.3f} | {s['rates']['tasks_within']}/{s['rates']['tasks']} | "
        f"{s['rates']['max_task_error']:.1f} |" for seed, s in by_seed.items())
    return ("# Progress against the schedule, week after week\n\n" + (__doc__ or "") + "\n"
            "| figure | over the seeds: mean [95 % interval], worst (N) |\n| --- | --- |\n" + table + "\n\n"
            f"{summary['verdicts']} verdicts in all, {summary['wrong']} wrong; {summary['collisions']} collisions. "
            + _seen_line(by_seed) + "\n\n"
            "| seed | seen / judged | precision built | recall built | precision not built | recall not built | "
            f"tasks within {WITHIN_POINTS:.0f} | largest task error |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n"
            + seeds + "\n\n![each week's verdicts over the seeds](verdicts.png)\n\n"
            "![each task's % complete over the weeks: measured (mean and range over the seeds), true, planned]"
            "(tasks.png)\n")


def _seen_line(by_seed: dict) -> str:
    """How many of the judged elements were seen, per kind and true state, over every seed and week."""
    total = {key: [sum(s["rates"]["observed"][key][i] for s in by_seed.values()) for i in (0, 1)]
             for key in next(iter(by_seed.values()))["rates"]["observed"]}
    return (f"Seen: {total['wall/built'][0]} of the {total['wall/built'][1]} walls and columns built, "
            f"{total['wall/not_built'][0]} of the {total['wall/not_built'][1]} not yet built, "
            f"{total['mullion/built'][0]} of the {total['mullion/built'][1]} mullions built and "
            f"{total['mullion/not_built'][0]} of the {total['mullion/not_built'][1]} not yet built "
            "(a mullion is never said not built); the rest not observed.")


def _write_csv(by_seed: dict, path: Path) -> None:
    lines = ["seed,week,judged,seen,wrong,tasks,tasks_within,max_task_error"]
    for seed, s in by_seed.items():
        for w in s["weeks"]:
            errors = [t["error"] for t in w["tasks"]]
            lines.append(f"{seed},{w['week']},{w['judged']},{w['seen']},{len(w['wrong'])},{len(errors)},"
                         f"{sum(e <= WITHIN_POINTS for e in errors)},{max(errors, default=0.0):.1f}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _plot_verdicts(by_seed: dict, path: Path) -> None:
    """Per week, the share of verdicts right and of judged elements seen, each a mean with its interval over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    weeks = [w["week"] for w in next(iter(by_seed.values()))["weeks"]]
    fig, ax = plt.subplots(figsize=(6.0, 3.2))
    for key, label, marker in (("right", "verdicts right", "o"), ("seen", "judged elements seen", "s")):
        spreads = []
        for i in range(len(weeks)):
            values = []
            for s in by_seed.values():
                w = s["weeks"][i]
                values.append(1.0 - len(w["wrong"]) / w["seen"] if key == "right" and w["seen"] else
                              (w["seen"] / w["judged"] if w["judged"] else 1.0))
            spreads.append(spread(values, worst="min"))
        means = [s["mean"] for s in spreads]
        ax.errorbar(weeks, means, yerr=[[m - s["low"] for m, s in zip(means, spreads)],
                                        [s["high"] - m for m, s in zip(means, spreads)]],
                    marker=marker, capsize=3, label=label)
    ax.axhline(0.95, color="grey", linestyle=":", label="0.95")
    ax.set_xlabel("week")
    ax.set_ylabel("share")
    ax.set_ylim(0, 1.05)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_tasks(by_seed: dict, truth: dict, path: Path) -> None:
    """A panel per task the survey measures: its % complete per week (mean and range over the seeds), the truth's
    (as the table scores it, by length) and the plan's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(by_seed.values()))["weeks"]
    ids = [t["id"] for t in first[0]["report_tasks"]
           if any(t2["id"] == t["id"] and t2["percent_complete"] is not None
                  for s in by_seed.values() for w in s["weeks"] for t2 in w["report_tasks"])]
    names = {t["id"]: t["identification"] for t in first[0]["report_tasks"]}
    true = {(w["week"], t["id"]): t for w in truth["weeks"] for t in w["tasks"]}
    cols = 4
    rows = (len(ids) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.3 * rows), squeeze=False, sharey=True)
    weeks = [w["week"] for w in first]
    for ax, task in zip(axes.flat, ids):
        measured = [[t["percent_complete"] for s in by_seed.values() for t in s["weeks"][i]["report_tasks"]
                     if t["id"] == task and t["percent_complete"] is not None] for i in range(len(weeks))]
        shown_weeks = [w for w, m in zip(weeks, measured) if m]
        means = [sum(m) / len(m) for m in measured if m]
        ax.fill_between(shown_weeks, [min(m) for m in measured if m], [max(m) for m in measured if m], alpha=0.3)
        ax.plot(shown_weeks, means, marker="o", markersize=3, label="surveyed")
        # the truth the table scores against: the task's length built over all its measured elements
        scored = [next((t["truth"] for s in by_seed.values() for t in s["weeks"][i]["tasks"] if t["id"] == task), None)
                  for i in range(len(weeks))]
        ax.plot([w for w, t in zip(weeks, scored) if t is not None], [t for t in scored if t is not None],
                color="black", linestyle="--", label="truth")
        ax.plot(weeks, [true[(w, task)]["planned_percent"] for w in weeks], color="grey", linestyle=":",
                label="plan")
        ax.set_title(names[task], fontsize=9)
        ax.set_ylim(-5, 105)
    for ax in list(axes.flat)[len(ids):]:
        ax.set_axis_off()
    axes.flat[0].legend(fontsize=7, loc="upper left")
    fig.supxlabel("week")
    fig.supylabel("% complete")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
