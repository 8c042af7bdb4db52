"""``bimnav report``: the site survey as an HTML page with pictures, for the site engineer."""

from __future__ import annotations

import argparse

from bimnav.cli._context import load, page_folder, print_json, site, site_state_file
from bimnav.cli._options import state_report_options


def add_parser(commands: argparse._SubParsersAction) -> None:
    report = commands.add_parser(
        "report", help="the site survey as an HTML page with pictures, for the site engineer",
        description="Write DIR/index.html and its pictures: the coverage per room, the deviations from the model "
                    "(with their evidence and GlobalIds), the elements the model lacks and the assets located, from "
                    "the site state. Any browser opens it; it needs neither bimnav nor a network.",
    )
    state_report_options(report, out="DIR")
    report.add_argument("--json", action="store_true", help="print what the page holds as JSON")
    report.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.exports.survey_report import write_report

    site_state_file(args.state)
    page_folder(args.out)
    surveyed = site(load(args), args, args.state)
    try:
        page = write_report(surveyed, args.out)
        counts = {"deviations": len(surveyed.deviations()), "new_elements": len(surveyed.new_elements()),
                  "assets": len(surveyed.assets())}
    finally:
        surveyed.close()
    if args.json:
        print_json({"page": str(page), **counts})
    else:
        print(f"wrote {page} ({counts['deviations']} deviations, {counts['new_elements']} new elements, "
              f"{counts['assets']} assets)")
    return 0
