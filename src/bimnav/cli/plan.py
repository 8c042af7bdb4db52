"""``bimnav plan``: the semantic room route between two rooms."""

from __future__ import annotations

import argparse

from bimnav.app.sanitize import shown
from bimnav.cli._context import load, print_json, site
from bimnav.cli._options import robot_option, site_options, storey_options, trip_options
from bimnav.errors import BimnavError

# bimnav.semantic.weights.TERMS, written out so that parsing arguments imports no numerics (bimnav.semantic
# brings in numba; a test checks that the two agree)
WEIGHT_TERMS = ("distance", "door", "material", "area", "scan_age", "hazard")


def add_parser(commands: argparse._SubParsersAction) -> None:
    plan = commands.add_parser(
        "plan", help="the semantic room route between two rooms",
        description="Plan a route by rooms and doors (Gallo's Shortest Sum B-Tree over the building's "
                    "hypergraph). Rooms match by GlobalId, Name or LongName, case-insensitive.",
    )
    trip_options(plan)
    plan.add_argument("--via", action="append", default=[], metavar="ROOM", help="pass through ROOM (repeatable)")
    site_options(plan)
    storey_options(plan)
    robot_option(plan)
    plan.add_argument("--weight", action="append", default=[], metavar="TERM=VALUE",
                      help=f"set a planner weight; terms: {', '.join(WEIGHT_TERMS)} (repeatable)")
    plan.add_argument("--return", dest="round_trip", action="store_true",
                      help="plan the way back too, preferring rooms the way there did not scan")
    plan.add_argument("--json", action="store_true", help="print JSON")
    plan.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.app.exports.route_report import route_text

    weights = parse_weights(args.weight)
    planned = site(load(args), args)
    if weights:
        planned.set_weights(weights)
    planner = planned.planner
    if args.round_trip:
        outbound, back = planner.round_trip(args.start, args.goal)
        new_rooms = [label for room, label in zip(back.rooms, back.room_labels) if room not in outbound.rooms]
        if args.json:
            print_json({"outbound": outbound.to_dict(), "return": back.to_dict(), "new_rooms_on_return": new_rooms})
        else:
            print("There:\n" + route_text(outbound) + "\n\nBack:\n" + route_text(back))
            print(f"\nRooms seen only on the way back: {', '.join(shown(r) for r in new_rooms) or 'none'}")
        return 0
    route = planner.route(args.start, args.goal, via=args.via)
    if args.json:
        print_json(route.to_dict())
    else:
        print(route_text(route))
    return 0


def parse_weights(specs: list[str]) -> dict[str, float]:
    """``--weight TERM=VALUE`` options as ``{term: value}``, each checked against the planner's terms."""
    from bimnav.semantic import DEFAULT_PROFILE

    weights = {}
    for spec in specs:
        term, sep, value = spec.partition("=")
        try:
            DEFAULT_PROFILE.with_weight(term.strip(), float(value))
        except (KeyError, ValueError) as exc:
            reason = exc.args[0] if isinstance(exc, KeyError) else f"{value!r} is not a non-negative number"
            raise BimnavError(f"--weight {spec!r}: {reason}" if sep else f"--weight {spec!r}: expected TERM=VALUE") from None
        weights[term.strip()] = float(value)
    return weights
