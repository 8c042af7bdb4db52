"""``bimnav study``: the user study (``study analyze``: the paper's Tables 2 and 3 from a study log)."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli._context import print_json


def add_parser(commands: argparse._SubParsersAction) -> None:
    study = commands.add_parser("study", help="the user study: analyse a study log")
    study_commands = study.add_subparsers(dest="study_command", metavar="STUDY_COMMAND", required=True)
    analyze = study_commands.add_parser("analyze", help="the paper's Table 2 and Table 3 from a study log CSV")
    analyze.add_argument("log", metavar="FILE.csv", type=Path)
    analyze.add_argument("--json", action="store_true", help="print JSON")
    analyze.set_defaults(run=run_analyze)


def run_analyze(args: argparse.Namespace) -> int:
    from bimnav.app.services.study import analyze, format_tables, read_log

    analysis = analyze(read_log(args.log))
    if args.json:
        print_json(analysis)
    else:
        print(format_tables(analysis))
    return 0
