"""``bimnav progress``: progress against the construction schedule, from a survey run."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from datetime import datetime
from pathlib import Path

from bimnav.app.sanitize import shown
from bimnav.cli._context import load, print_json, site, site_state_file
from bimnav.cli._options import model_option, robot_option
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    progress = commands.add_parser(
        "progress", help="progress against the construction schedule: each element's state, each task's %% complete",
        description="From a survey run of the site state (by default the last): each scheduled element's state as "
                    "the lidar saw it (built, not_built, not_observed, not_judged) and, per task of the model's "
                    "schedule, its elements built, not built and not observed, its % complete, its plan's, and "
                    "whether it is behind on the survey's date.")
    progress.add_argument("file", metavar="FILE.ifc", type=Path)
    progress.add_argument("--state", required=True, type=Path, metavar="SITE.db", help="the site state (SQLite)")
    progress.add_argument("--run", type=int, metavar="RUN", dest="run_number", help="the survey run (default: the last)")
    progress.add_argument("--date", type=_date, metavar="DATE",
                          help="the day the schedule is read on, ISO 8601 (2026-04-03 or 2026-04-03T17:00; "
                               "default: when the run finished)")
    progress.add_argument("--json", action="store_true", help="print the progress as JSON")
    progress.add_argument("-o", "--out", type=Path, metavar="DIR",
                          help="also write DIR/progress.json, DIR/elements.csv (one line per element), DIR/index.html "
                               "(the report: tasks, a plan per storey coloured by state, the progress curves), "
                               "DIR/progress.bcf (a topic per late task; needs bimnav[bcf]) and DIR/progress.ifc "
                               "(a copy of the model with the tasks' actual dates and each element's state)")
    model_option(progress)
    robot_option(progress)
    progress.set_defaults(run=run)


def _date(text: str) -> datetime:
    try:
        return datetime.fromisoformat(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is no date (write it 2026-04-03)") from None


def run(args: argparse.Namespace) -> int:
    from bimnav.app.services.progress import progress, select_run

    site_state_file(args.state)
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        raise BimnavError(f"{args.out}: not a folder")
    building = load(args)
    surveyed = site(building, args, args.state)
    try:
        runs = surveyed.survey_runs()
        chosen = select_run(runs, args.run_number)
        report = progress(building, chosen, args.date, runs)
        if args.out is not None:
            _write(report, args.out)
            earlier = [progress(building, r, None, runs) for r in runs
                       if r["run"] < chosen["run"] and "element_states" in r["record"]]
            _exports(args, building, surveyed, [*earlier, report])
    finally:
        surveyed.close()
    if args.json:
        print_json(report)
        return 0
    print(f"run {report['run']} on {report['date']}: {shown(report['schedule'])}")
    print(f"  {'Task':<40} {'Built':>5} {'Not':>5} {'Unseen':>6} {'Done':>6} {'Plan':>6}")
    for task in report["tasks"]:
        done = "-" if task["percent_complete"] is None else f"{task['percent_complete']:.0f}%"
        done += "*" if task["basis"] == "extrapolated" else ""
        print(f"  {shown(task['name'])[:40]:<40} {task['built']:>5} {task['not_built']:>5} {task['not_observed']:>6} "
              f"{done:>6} {task['planned_percent']:>5.0f}%" + ("  behind" if task["behind"] else ""))
    if any(task["basis"] == "extrapolated" for task in report["tasks"]):
        print("  * from the part of its walls and columns the survey saw, standing for the rest")
    return 0


def _write(report: dict, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "progress.json").write_text(json.dumps(report, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    with (out / "elements.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=["id", "class", "state", "task", "length_m",
                                                         "first_seen_built"])
        writer.writeheader()
        writer.writerows(report["elements"])
    print(f"wrote {out / 'progress.json'} and {out / 'elements.csv'}", file=sys.stderr)


def _exports(args: argparse.Namespace, building, surveyed, reports: list[dict]) -> None:
    """DIR/index.html, DIR/progress.bcf and DIR/progress.ifc of the last of ``reports`` (the earlier runs'
    give the curves); where one cannot be written (no bcf-client, an IFC2X3 model), a warning and no file."""
    from bimnav.app.exports.progress_bcf import FILE_NAME, write_progress_bcf
    from bimnav.app.exports.progress_report import write_progress_report
    from bimnav.errors import MissingExtraError
    from bimnav.ifc.progress_out import write_progress

    out, report = args.out, reports[-1]
    print(f"wrote {write_progress_report(building, reports, out)}", file=sys.stderr)
    try:
        topics = write_progress_bcf(out / FILE_NAME, surveyed, report)
        print(f"wrote {len(topics)} late task(s) into {out / FILE_NAME}", file=sys.stderr)
    except MissingExtraError as exc:
        print(f"bimnav: warning: {FILE_NAME} not written: {exc}", file=sys.stderr)
    try:
        print(f"wrote {write_progress(args.file, out / 'progress.ifc', building, report)}", file=sys.stderr)
    except BimnavError as exc:
        print(f"bimnav: warning: progress.ifc not written: {exc}", file=sys.stderr)
