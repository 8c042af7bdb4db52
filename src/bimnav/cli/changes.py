"""``bimnav changes``: what changed on the site between two survey runs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.app.sanitize import shown
from bimnav.cli._context import load, page_folder, print_json, site, site_state_file
from bimnav.cli._options import state_report_options


def add_parser(commands: argparse._SubParsersAction) -> None:
    changes = commands.add_parser(
        "changes", help="what changed between two survey runs: deviations, new elements, assets, rooms not seen",
        description="Compare two survey runs of the site state (by default the last two): the deviations from the "
                    "model and the elements it lacks that are new, still there or resolved, the assets that moved "
                    "further than their located uncertainty, and the rooms not seen this time. Writes DIR/index.html "
                    "with a plan per storey, and DIR/changes.bcf (BCF 3.0, needs bimnav[bcf]) with a topic per change "
                    "that keeps its GUID from report to report: a comment per run that saw it, Closed once resolved.",
    )
    state_report_options(changes, out="DIR")
    changes.add_argument("--since", type=int, metavar="RUN", help="the earlier run (default: the one before --until)")
    changes.add_argument("--until", type=int, metavar="RUN", help="the later run (default: the last)")
    changes.add_argument("--json", action="store_true", help="print the changes as JSON")
    changes.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.exports.changes_report import write_changes_report
    from bimnav.app.services.changes import compare, select_runs

    site_state_file(args.state)
    page_folder(args.out)
    building = load(args)
    surveyed = site(building, args, args.state)
    try:
        runs = surveyed.survey_runs()
        since, until = select_runs(runs, args.since, args.until)
        found = compare(since["record"], until["record"])
        page = write_changes_report(building, since, until, found, args.out)
        bcf, topics = _bcf(surveyed, runs, since, until, found, args.out)
    finally:
        surveyed.close()
    if args.json:
        print_json({"since": since["run"], "until": until["run"], "bcf": bcf and str(bcf),
                    "changes": [c.to_dict() for c in found]})
    else:
        print(f"run {since['run']} → run {until['run']}: {len(found)} change(s); wrote {page}")
        for change in found:
            print(f"  {change.status:8} {change.kind}: {shown(change.element or change.asset or change.room or '')}")
        if bcf is not None:
            print(f"wrote {topics} topic(s) into {bcf}")
    return 0


def _bcf(surveyed, runs: list[dict], since: dict, until: dict, found, out: Path) -> tuple[Path | None, int]:
    """DIR/changes.bcf and its number of topics; without bcf-client, a warning and no file."""
    from bimnav.app.exports.changes_bcf import FILE_NAME, write_changes_bcf
    from bimnav.errors import MissingExtraError

    try:
        topics = write_changes_bcf(out / FILE_NAME, surveyed, runs, since, until, found)
    except MissingExtraError as exc:
        print(f"bimnav: warning: {FILE_NAME} not written: {exc}", file=sys.stderr)
        return None, 0
    return out / FILE_NAME, len(topics)
