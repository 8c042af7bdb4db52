"""Vertical connections (stairs, ramps, lifts): which storeys each one reaches, the space it opens onto on
each, and the ones a user declares where the model lacks them.

A stair or ramp reaches every storey whose floor lies within its heights (the model's own elevations,
give or take :data:`REACH_M`: a flight's last riser lands on the slab above its top tread); a lift, every
storey on which a space stands over it (its shaft, drawn on each floor) besides its own. On each storey
it opens onto the space that covers most of it there, and a robot stands in the part of that space the
connection leaves free (a stairwell's landing). A stack of stair spaces one above the other with no
stair element in them is a stair too (``source="stairwell"``).

A site file (TOML) declares the connections a model lacks — a hoist on a building site, a lift the
architect left out::

    [[connector]]
    name = "Hoist A"
    kind = "lift"                     # lift, ramp or stair
    storeys = ["Level 1", "Level 2"]  # storey names or GlobalIds
    at = [22.7, -20.7]                # x, y in the model's plan, metres
    rooms = ["123", "223"]            # optional: the room it opens onto on each storey
    size_m = [1.6, 1.6]               # optional: its plan, metres (default 1.5 × 1.5)
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from shapely.geometry import box
from shapely.ops import polylabel

from bimnav.building.labels import fold
from bimnav.building.model import Building, Landing, Space, Storey, VerticalConnection
from bimnav.errors import BimnavError
from bimnav.geometry.polygons import Footprint, as_polygon, polygon_parts

KINDS = ("lift", "ramp", "stair")
REACH_M = 0.5  # a storey's floor this far above a stair's top tread (or below its foot) is still reached
CLEAR_M = 0.3  # a robot waits this far off a connection's plan, in the space it opens onto
NEAR_M = 1.0  # with no space over it, a connection opens onto a space of that storey this close
STAND_M = 0.3  # a landing lies this far at least from the edges of the free floor it is on: a robot stands there
BESIDE_M = 1.5  # a connection filling its room has its landing in the next space, this far from it at most
STAIR_WORDS = {"stair", "stairs", "staircase", "stairwell", "stairway", "treppe", "treppenhaus", "escalier",
               "escalera", "scala", "楼梯"}
DEFAULT_SIZE_M = (1.5, 1.5)


def land(connection: VerticalConnection, storeys: Sequence[Storey], spaces: Sequence[Space]) -> VerticalConnection:
    """``connection`` with its landings: the storeys it reaches, lowest first, and the space on each."""
    reached = [s for s in storeys if _reaches(connection, s, spaces)]
    landings = tuple(_landing(connection.footprint, s.id, [sp for sp in spaces if sp.storey == s.id])
                     for s in sorted(reached, key=lambda s: s.elevation_m))
    return replace(connection, landings=landings)


def _reaches(connection: VerticalConnection, storey: Storey, spaces: Sequence[Space]) -> bool:
    # a stair's heights outrank the storey the model files it on (a flight to the top floor filed on
    # the ground floor reaches the ground floor no more than a person on it does)
    if connection.z_range_m is not None:
        low, high = connection.z_range_m
        if low - REACH_M <= storey.elevation_m <= high + REACH_M:
            return True
    elif storey.id == connection.storey:
        return True
    if connection.kind == "lift":  # a shaft: a space stands over the cab on every floor it serves
        point = connection.footprint.representative_point()
        return any(sp.storey == storey.id and sp.footprint.contains(point) for sp in spaces)
    return False


def _landing(footprint: Footprint, storey: str, spaces: Sequence[Space]) -> Landing:
    over = [(sp.footprint.intersection(footprint).area, sp) for sp in spaces if sp.footprint.intersects(footprint)]
    over = [(area, sp) for area, sp in over if area > 0]
    space: Space | None = None
    if over:
        space = max(over, key=lambda pair: (pair[0], pair[1].id))[1]
        if _standing_point(space, footprint) == space.interior_point:  # it fills its room: wait beside the room
            beside = _beside(footprint, [sp for sp in spaces if sp is not space])
            if beside is not None:
                return Landing(storey, beside[0].id, beside[1])
    else:
        near = [(sp.footprint.distance(footprint), sp.id, sp) for sp in spaces]
        near = [n for n in near if n[0] <= NEAR_M]
        space = min(near)[2] if near else None
    if space is None:
        point = footprint.representative_point()
        return Landing(storey, None, (float(point.x), float(point.y)))
    return Landing(storey, space.id, _standing_point(space, footprint))


def _standing_point(space: Space, footprint: Footprint, within: Footprint | None = None) -> tuple[float, float]:
    """The middle of the largest part of ``space`` (within ``within``) the connection leaves free, where
    that part is wide enough to stand in (:data:`STAND_M` from its edges); else the space's own point."""
    room = space.footprint if within is None else space.footprint.intersection(within)
    free = polygon_parts(as_polygon(room.difference(footprint.buffer(CLEAR_M))))
    if free:
        largest = max(free, key=lambda p: p.area)
        if largest.area >= 0.25:
            pole = polylabel(largest, tolerance=0.05)
            if largest.exterior.distance(pole) >= STAND_M:
                return (float(pole.x), float(pole.y))
    return space.interior_point


def _beside(footprint: Footprint, spaces: Sequence[Space]) -> tuple[Space, tuple[float, float]] | None:
    """A connection that fills the room it stands in (a lift in a shaft room, the free floor round it
    too narrow to stand on): the nearest space within :data:`NEAR_M`, and the middle of the part of it
    within :data:`BESIDE_M` of the connection that it leaves free; None where none has room to stand."""
    reach = footprint.buffer(CLEAR_M + BESIDE_M)
    for _, _, space in sorted((sp.footprint.distance(footprint), sp.id, sp) for sp in spaces
                              if sp.footprint.distance(footprint) <= NEAR_M):
        point = _standing_point(space, footprint, within=reach)
        if point != space.interior_point:
            return space, point
    return None


def stairwells(spaces: Sequence[Space], storeys: Sequence[Storey],
               connections: Sequence[VerticalConnection]) -> list[VerticalConnection]:
    """Stairs that the model draws only as spaces: a stair space over another on the storey below, the
    two not already joined by a connection that lands in both."""
    order = sorted(storeys, key=lambda s: s.elevation_m)
    joined = {frozenset((a.space, b.space)) for c in connections for a, b in zip(c.landings, c.landings[1:])}
    stairs = [s for s in spaces if _is_stair_space(s)]
    out = []
    for lower_storey, upper_storey in zip(order, order[1:]):
        lowers = [s for s in stairs if s.storey == lower_storey.id]
        uppers = [s for s in stairs if s.storey == upper_storey.id]
        for low in lowers:
            for up in uppers:
                shared = low.footprint.intersection(up.footprint)
                if shared.area < 0.25 * min(low.area_m2, up.area_m2) or frozenset((low.id, up.id)) in joined:
                    continue
                out.append(VerticalConnection(
                    f"stairwell:{low.id}", low.label, "stair", low.storey, as_polygon(shared),
                    (Landing(lower_storey.id, low.id, low.interior_point), Landing(upper_storey.id, up.id, up.interior_point)),
                    source="stairwell"))
    return out


def _is_stair_space(space: Space) -> bool:
    words = set(re.split(r"[\W_]+", fold(f"{space.name} {space.long_name}")))
    return bool(words & STAIR_WORDS)


# -- the site file -------------------------------------------------------------------------------------
def with_connectors(building: Building, path: str | Path) -> Building:
    """``building`` with the connections declared in the TOML site file at ``path`` (see the module)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise BimnavError(f"{path}: no such connectors file") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise BimnavError(f"{path}: not a TOML connectors file ({exc})") from None
    unknown = sorted(set(data) - {"connector"})
    entries = data.get("connector")
    if unknown or not isinstance(entries, list) or not entries:
        raise BimnavError(f"{path}: expected one or more [[connector]] tables"
                          + (f", got {', '.join(unknown)}" if unknown else ""))
    taken = {v.id for v in building.vertical_connections}
    declared = []
    for number, entry in enumerate(entries, 1):
        connection = _declared(path, number, entry, building)
        if connection.id in taken:
            raise BimnavError(f"{path}: connector {number}: {connection.name!r} is declared twice")
        taken.add(connection.id)
        declared.append(connection)
    return replace(building, vertical_connections=building.vertical_connections + tuple(declared))


_FIELDS = {"name", "kind", "storeys", "at", "rooms", "size_m"}


def _declared(path: Path, number: int, entry, building: Building) -> VerticalConnection:
    where = f"{path}: connector {number}"
    if not isinstance(entry, dict):
        raise BimnavError(f"{where}: expected a table")
    unknown = sorted(set(entry) - _FIELDS)
    if unknown:
        raise BimnavError(f"{where}: unknown field(s) {', '.join(unknown)}; known: {', '.join(sorted(_FIELDS))}")
    name, kind = entry.get("name"), entry.get("kind")
    if not isinstance(name, str) or not name.strip():
        raise BimnavError(f"{where}: name must be a non-empty text")
    if kind not in KINDS:
        raise BimnavError(f"{where} ({name}): kind must be one of {', '.join(KINDS)}, got {kind!r}")
    storeys = entry.get("storeys")
    if not isinstance(storeys, list) or len(storeys) < 2 or not all(isinstance(s, str) for s in storeys):
        raise BimnavError(f"{where} ({name}): storeys must list two or more storey names")
    try:
        found = [building.storey(s) for s in storeys]
    except BimnavError as exc:
        raise BimnavError(f"{where} ({name}): {exc} (its storeys: "
                          f"{', '.join(repr(s.name) for s in building.storeys)})") from None
    if len({s.id for s in found}) != len(found):
        raise BimnavError(f"{where} ({name}): a storey is listed twice")
    x, y = _numbers(where, name, entry.get("at"), "at")
    width, depth = _numbers(where, name, entry.get("size_m", list(DEFAULT_SIZE_M)), "size_m")
    if width <= 0 or depth <= 0:
        raise BimnavError(f"{where} ({name}): size_m must be positive")
    footprint = box(x - width / 2, y - depth / 2, x + width / 2, y + depth / 2)
    rooms = entry.get("rooms")
    if rooms is not None and (not isinstance(rooms, list) or len(rooms) != len(found)):
        raise BimnavError(f"{where} ({name}): rooms must name one room for each of its {len(found)} storeys")
    pairs = sorted(zip(found, rooms if rooms is not None else [None] * len(found)), key=lambda p: p[0].elevation_m)
    landings = []
    for storey, room in pairs:
        on_storey = [s for s in building.spaces if s.storey == storey.id]
        if room is None:
            landings.append(_landing(footprint, storey.id, on_storey))
            continue
        space = building.space(str(room))
        if space.storey != storey.id:
            raise BimnavError(f"{where} ({name}): room {room!r} is not on {storey.name}")
        landings.append(Landing(storey.id, space.id, _standing_point(space, footprint)))
    return VerticalConnection(f"site:{name.strip()}", name.strip(), kind, pairs[0][0].id, footprint,
                              tuple(landings), source="site file")


def _numbers(where: str, name: str, value, key: str) -> tuple[float, float]:
    ok = isinstance(value, list) and len(value) == 2 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    if not ok:
        raise BimnavError(f"{where} ({name}): {key} must be two numbers [x, y] in metres, got {value!r}")
    return float(value[0]), float(value[1])
