"""What a command's arguments name, made for its handler: the building, its site, the robot; and the
printing that several commands share."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def site_state_file(path: Path) -> Path:
    """A site state a command reads: it must be there (opening would make an empty one)."""
    from bimnav.errors import BimnavError

    if not path.is_file():
        raise BimnavError(f"{path}: no such site state file")
    return path


def page_folder(path: Path) -> Path:
    """Where a command writes a page with its pictures: a folder, made if need be."""
    from bimnav.errors import BimnavError

    if path.exists() and not path.is_dir():
        raise BimnavError(f"{path}: not a folder (a page is written there with its pictures)")
    return path


def load(args: argparse.Namespace, *, storey: str | None = None):
    """The command's building: its file, with the model options it was given; only the storey named
    ``storey`` when given (a big model's other storeys are not read)."""
    from bimnav.building.connectors import with_connectors
    from bimnav.ifc import load_building

    building = load_building(args.file, use_space_boundaries=not getattr(args, "no_space_boundaries", False),
                             derive_rooms=True if getattr(args, "derive_rooms", False) else None, storey=storey)
    connectors = getattr(args, "connectors", None)
    return building if connectors is None else with_connectors(building, connectors)


def site(building, args: argparse.Namespace, state: Path | None = None):
    """The site of ``building`` for the command's robot, with its --hazard and --closed-door."""
    from bimnav.navigation import Site, SiteStore

    made = Site(building, store=SiteStore(state) if state else None, robot=robot(args))
    for room in getattr(args, "hazard", ()):
        made.set_hazard(room)
    for door in getattr(args, "closed_door", ()):
        made.set_door_closed(door)
    for connection in getattr(args, "out_of_service", ()):
        made.set_out_of_service(connection)
    if getattr(args, "allow_handover", False):
        made.set_handover_allowed(True)
    return made


def robot(args: argparse.Namespace):
    """The command's robot: its --robot-profile, else the Jackal."""
    from bimnav.building.robot_spec import JACKAL, load_robot_profile
    from bimnav.errors import BimnavError

    profile = getattr(args, "robot_profile", None)
    if profile is not None and _per_robot(profile):
        raise BimnavError(f"--robot-profile {profile!r} gives a profile to each robot by id: that goes with "
                          "--robots N (or several --namespace), not one robot")
    return JACKAL if profile is None else load_robot_profile(profile)


def _per_robot(text: str) -> bool:
    return "=" in text and not Path(text).is_file()


def robot_profiles(args: argparse.Namespace, ids: Sequence[str]) -> dict[str, Any]:
    """Each robot's profile by id (in ``ids``' order): ``--robot-profile NAME|FILE`` is every robot's;
    ``--robot-profile r1=jackal,r2=legged`` names each robot's (one left out is a Jackal). A robot named
    that is not one of ``ids``, one named twice, or a pair that is not ``ID=NAME|FILE``: a
    :class:`BimnavError` naming it."""
    from bimnav.building.robot_spec import JACKAL, load_robot_profile
    from bimnav.errors import BimnavError

    text = getattr(args, "robot_profile", None)
    if text is None or not _per_robot(text):
        every = robot(args)
        return dict.fromkeys(ids, every)
    given: dict[str, Any] = {}
    for pair in text.split(","):
        name, _, profile = (part.strip() for part in pair.partition("="))
        if not name or not profile or "=" in profile:
            raise BimnavError(f"--robot-profile {text!r}: {pair.strip()!r} is not ID=NAME|FILE "
                              "(e.g. r1=jackal,r2=legged)")
        if name not in ids:
            raise BimnavError(f"--robot-profile {text!r}: there is no robot {name!r}; the robots are {', '.join(ids)}")
        if name in given:
            raise BimnavError(f"--robot-profile {text!r}: robot {name} is given two profiles")
        given[name] = load_robot_profile(profile)
    return {name: given.get(name, JACKAL) for name in ids}


def print_json(document: Any) -> None:
    json.dump(document, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def print_building(building, as_json: bool, joined=None) -> None:
    """What bimnav extracted from a model (``inspect``, ``demo --json``): JSON or a table."""
    from bimnav.app.exports.inspect_report import building_summary, building_table

    if as_json:
        print_json(building_summary(building, joined))
    else:
        print(building_table(building, joined))
