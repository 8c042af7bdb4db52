"""``bimnav bcf``: the site survey's findings as a BCF 3.0 file for BIM tools."""

from __future__ import annotations

import argparse
from pathlib import Path

from bimnav.cli._context import load, print_json, site, site_state_file
from bimnav.cli._options import state_report_options
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    bcf = commands.add_parser(
        "bcf", help="the site survey's findings as a BCF 3.0 file for BIM tools",
        description="Write a BCF 3.0 file (BIM Collaboration Format) with a topic per as-built deviation (a wall "
                    "not built, a partition the model lacks, a door found closed or blocked), element the robot saw "
                    "that the model lacks, located asset, construction zone and unscanned room of the site state: "
                    "its title, a description with the evidence, the IFC GlobalIds concerned, a viewpoint above it "
                    "looking down and a snapshot of the map around it. Needs bimnav[bcf].",
    )
    state_report_options(bcf, out="FINDINGS.bcf")
    bcf.add_argument("--write-ifc", type=Path, metavar="COPY.ifc",
                     help="also write a copy of FILE.ifc with the deviations and new elements (never FILE.ifc itself)")
    bcf.add_argument("--json", action="store_true", help="print the topics written as JSON")
    bcf.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.exports.bcf import site_findings, write_bcf

    site_state_file(args.state)
    if args.out.suffix.lower() != ".bcf":
        raise BimnavError(f"{args.out}: the output file must end in .bcf")
    if args.write_ifc is not None and args.write_ifc.resolve() == args.file.resolve():
        raise BimnavError(f"{args.write_ifc}: write the findings into a copy, not over the model itself")
    surveyed = site(load(args), args, args.state)
    try:
        findings = site_findings(surveyed)
        path = write_bcf(args.out, surveyed, findings)
        if args.write_ifc is not None:
            from bimnav.ifc.findings_out import write_findings

            write_findings(args.file, args.write_ifc, surveyed.building, new_elements=surveyed.new_elements(),
                           deviations=[d.to_dict() for d in surveyed.deviations()])
    finally:
        surveyed.close()
    if args.json:
        print_json({"file": str(path), "ifc_copy": str(args.write_ifc) if args.write_ifc else None,
                    "topics": [{"kind": f.kind, "title": f.title, "global_ids": list(f.global_ids)} for f in findings]})
    else:
        print(f"wrote {len(findings)} topics into {path}")
        if args.write_ifc is not None:
            print(f"wrote the deviations and new elements into {args.write_ifc}")
    return 0
