"""``bimnav locate-assets``: UWB beacon positions from a recorded log."""

from __future__ import annotations

import argparse
from datetime import UTC
from pathlib import Path

from bimnav.cli import finite
from bimnav.cli._context import print_json, site
from bimnav.errors import BimnavError


def add_parser(commands: argparse._SubParsersAction) -> None:
    assets = commands.add_parser(
        "locate-assets", help="UWB beacon positions from a recorded log (inverted trilateration)",
        description="Locate every anchor (beacon) of a UWB log from the tag's own positions: ranges that "
                    "change faster than the tag moved are gated, the rest fitted all at once (linear least "
                    "squares refined by Trust Region Reflective, then a Huber loss at 3 sigma of the range "
                    "noise, so far-off ranges weigh less instead of being dropped). Windows of 70 positions "
                    "at least 10 cm apart grade the data: those of degenerate geometry (a straight line, a "
                    "narrow view, a mirror ambiguity) are counted with their reason, and an anchor no window "
                    "held is still placed, with quality 'whole log' and the covariance it earns.",
    )
    assets.add_argument("ranges", metavar="RANGES.csv", type=Path)
    height = assets.add_mutually_exclusive_group(required=True)
    height.add_argument("--anchors-z", type=Path, metavar="FILE", help="CSV with anchor_id and z (other columns ignored)")
    height.add_argument("--anchor-height", type=finite, metavar="Z", help="one height for every beacon, metres")
    assets.add_argument("--bias", type=finite, default=0.0, metavar="B", help="the tag's known range bias, metres")
    assets.add_argument("--ifc", type=Path, metavar="MODEL.ifc", help="the building: name the room each asset is in")
    assets.add_argument("--write-ifc", type=Path, metavar="OUT.ifc", help="with --ifc: a copy of it with the assets")
    assets.add_argument("--state", type=Path, metavar="SITE.db", help="with --ifc: record the assets in the site state")
    assets.add_argument("--json", action="store_true", help="print JSON")
    assets.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.services.locate_assets import locate_assets
    from bimnav.app.services.uwb_files import read_anchors

    anchors_z = None
    if args.anchors_z is not None:
        anchors_z = {k: v[0] for k, v in read_anchors(args.anchors_z, z_only=True).items()}
    result = locate_assets(args.ranges, anchors_z=anchors_z, anchor_height=args.anchor_height, bias_m=args.bias)
    if (args.write_ifc or args.state) and not args.ifc:
        raise BimnavError("--write-ifc and --state need the building: give --ifc MODEL.ifc")
    if args.ifc:
        from datetime import datetime

        from bimnav.app.services.locate_assets import record_assets
        from bimnav.ifc import load_building
        building = load_building(args.ifc)
        recorded = site(building, args, args.state) if args.state else None
        result["anchors"] = record_assets(result, building, site=recorded, write_ifc=args.write_ifc,
                                          detected_at=datetime.now(UTC).isoformat(timespec="seconds"))
        if recorded is not None:
            recorded.close()
    if args.json:
        print_json(result)
    else:
        print(f"{'anchor':<24} {'x m':>9} {'y m':>9} {'z m':>7} {'windows':>8} {'std x':>7} {'std y':>7}")
        for a in result["anchors"]:
            print(f"{a['id']:<24} {a['x']:9.3f} {a['y']:9.3f} {a['z']:7.2f} {a['detections']:8d} "
                  f"{a['std_x']:7.3f} {a['std_y']:7.3f}")
        rejected = ", ".join(f"{k}: {v}" for k, v in result["rejected_windows"].items()) or "none"
        print(f"rejected: {rejected}; malformed rows: {result['malformed_rows']} of {result['rows']}")
    return 0
