"""``bimnav experiment NAME --out DIR``: one experiment, or ``all`` of them into ``DIR/<name>/``
with ``DIR/README.md`` joining their sections and ``DIR/summary.json`` their summaries."""

from __future__ import annotations

import json
import os
import re
import sys
import time
from pathlib import Path

from bimnav.experiments import paper, parallel
from bimnav.experiments.report import demo_model

NAMES = ("uwb", "glass", "hazard", "coverage", "study", "missions")


def run_experiment(name: str, out_dir: Path, *, seeds: int = 10, seed: int = 0, operators: int = 8,
                   office_a: Path | None = None, pairs: int = 20, sweep_draws: int = 2) -> dict:
    """One experiment into ``out_dir``, its independent runs on every core (:mod:`.parallel`)."""
    with parallel.workers():
        return _run(name, out_dir, seeds=seeds, seed=seed, operators=operators, office_a=office_a, pairs=pairs,
                    sweep_draws=sweep_draws)


def _run(name: str, out_dir: Path, *, seeds: int, seed: int, operators: int, office_a: Path | None,
         pairs: int, sweep_draws: int) -> dict:
    if name == "uwb":
        from bimnav.experiments.uwb import write_uwb_experiment

        return write_uwb_experiment(demo_model(out_dir), out_dir, seed=seed, seeds=seeds, sweep_draws=sweep_draws)
    if name == "glass":
        from bimnav.experiments.glass import write_glass_experiment

        return write_glass_experiment(demo_model(out_dir), out_dir, seeds=seeds)
    if name == "hazard":
        from bimnav.experiments.hazard import run_hazard_experiment

        return run_hazard_experiment(out_dir, office_a=office_a, seeds=seeds)
    if name == "coverage":
        from bimnav.experiments.coverage import run_coverage_experiment

        return run_coverage_experiment(out_dir, office_a=office_a)
    if name == "as-built":  # not in ``all``: twenty whole survey tours
        from bimnav.experiments.as_built import run_as_built_experiment

        return run_as_built_experiment(out_dir, seeds=seeds)
    if name == "survey-changes":  # not in ``all``: ten series of five whole-floor surveys
        from bimnav.experiments.survey_changes import run_survey_changes_experiment

        return run_survey_changes_experiment(out_dir, seeds=tuple(range(seeds)))
    if name == "progress":  # not in ``all``: five series of eight whole-floor surveys
        from bimnav.experiments.progress_series import run_build_progress_experiment

        return run_build_progress_experiment(out_dir, seeds=tuple(range(seeds)), office_a=office_a)
    if name == "missions":
        from bimnav.experiments.missions import run_missions_experiment

        return run_missions_experiment(out_dir, pairs=pairs)
    from bimnav.experiments.study_report import run_study_experiment

    return run_study_experiment(out_dir, operators=operators)


def run_all(out_dir: Path, **options) -> dict:
    """Every experiment of :data:`NAMES`, one after the other, each spreading its runs over the cores;
    the time each took and the machine's load are printed and kept (``summary.json``'s ``wall_time_s``,
    ``machine``)."""
    times: dict[str, float] = {}
    cpu: dict[str, float] = {}
    with parallel.workers() as count:
        print(f"on {count} process{'es' if count > 1 else ''}; load average {os.getloadavg()[0]:.1f}",
              file=sys.stderr, flush=True)
        for number, name in enumerate(NAMES, start=1):
            print(f"[{number}/{len(NAMES)}] {name}…", file=sys.stderr, flush=True)
            started, processor = time.perf_counter(), parallel.cpu_s()
            run_experiment(name, out_dir / name, **options)
            times[name] = round(time.perf_counter() - started, 1)
            cpu[name] = round(parallel.cpu_s() - processor, 1)
            print(f"      done in {times[name]:.0f} s, {cpu[name]:.0f} s of processor time (load average "
                  f"{os.getloadavg()[0]:.1f})", file=sys.stderr, flush=True)
    times["total"] = round(sum(times.values()), 1)
    cpu["total"] = round(sum(cpu.values()), 1)
    return assemble(out_dir, times, machine={"processes": count, "cores": len(os.sched_getaffinity(0)),
                                             "load_average_at_end": round(os.getloadavg()[1], 1),
                                             "processor_time_s": cpu})


def assemble(out_dir: Path, times: dict[str, float] | None = None, machine: dict | None = None) -> dict:
    """``DIR/README.md`` and ``DIR/summary.json`` from the sections in ``DIR/<name>/`` (after
    :func:`run_all`, or after one section was run again into its folder)."""
    summaries: dict = {}
    sections = []
    for name in NAMES:
        folder = out_dir / name
        if not (folder / f"{name}.md").exists():
            continue
        summaries[name] = json.loads((folder / "summary.json").read_text())
        text = (folder / f"{name}.md").read_text()
        sections.append(re.sub(r"!\[([^\]]*)\]\(([^)]+)\)", rf"![\1]({name}/\2)", text))
    if times is None and (out_dir / "summary.json").exists():
        times = json.loads((out_dir / "summary.json").read_text()).get("wall_time_s")
    times = times or {}
    summaries["wall_time_s"] = times
    if machine is None and (out_dir / "summary.json").exists():
        machine = json.loads((out_dir / "summary.json").read_text()).get("machine")
    if machine:
        summaries["machine"] = machine
    (out_dir / "summary.json").write_text(json.dumps(summaries, indent=1))
    walls = ", ".join(f"{k} {v:.0f} s" for k, v in times.items())
    if machine:
        walls += (f"; {machine['processes']} processes on {machine['cores']} cores, load average "
                  f"{machine['load_average_at_end']:g} over the last 5 minutes")
        if machine.get("processor_time_s"):
            walls += f"; processor time {machine['processor_time_s']['total']:.0f} s in all"
    header = ("# bimnav: the paper's results, reproduced in the digital twin\n\n"
              f"{paper.section('report')['citation']}. Every number below was computed by `bimnav experiment all`"
              + (f" (wall time per section: {walls})" if walls else "") + ".\n\n")
    (out_dir / "README.md").write_text(header + agreement_table(summaries) + "\n\n".join(sections))
    return summaries


def agreement_table(summaries: dict) -> str:
    """The report's first lines: every reproduced number, the paper's beside ours (with its interval),
    and whether they agree; the rows that do not, counted first."""
    rows = [row for name in NAMES for row in (summaries.get(name) or {}).get("headline", [])]
    if not rows:
        return ""
    disagree = [r for r in rows if not r["agrees"].startswith("yes")]
    lines = [f"**Where this differs from the paper: {len(disagree)} of {len(rows)} reproduced numbers do not agree "
             "(or cannot be compared)**" + (": " + "; ".join(r["figure"] for r in disagree) + "." if disagree else "."),
             "Intervals are bootstrap 95 % intervals of the mean over the N seeds, operators or room pairs named; "
             "*worst* is the worst single run.", "",
             "| figure | paper | bimnav (95 % interval, worst, N) | agrees? |", "|---|---|---|---|"]
    lines += [f"| {r['figure']} | {r['paper']} | {r['bimnav']} | {r['agrees']} |" for r in rows]
    bare = [name for name in NAMES if name in summaries and not (summaries[name] or {}).get("headline")]
    if bare:
        lines += ["", f"Not in this table (their sections give their own numbers, without intervals here): "
                  f"{', '.join(bare)}."]
    return "\n".join(lines) + "\n\n"
