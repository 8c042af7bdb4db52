"""Ways between rooms that are not doors: spaces that touch along a stretch no wall stands on.

Real models join many spaces without a door: an open-plan office drawn as several spaces, Revit's
room separation lines (space boundaries with no element), a corridor that opens into a hall. Where
two spaces of a storey touch (their outlines within ``touch_m``) along a stretch that no wall,
column or window covers and that is wide enough for the robot, the robot can pass: each such
stretch becomes an *opening*, a :class:`Door` without a panel (operation ``OPENING``, link source
``open_plan``), so the room graph, the cascade and the GUI treat it as they treat a door.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import shapely
from shapely import STRtree
from shapely.geometry import LineString, MultiLineString

from bimnav.building.model import Door, LinkSource, Space
from bimnav.geometry.polygons import Footprint

OPENING = "OPENING"  # the operation type of an opening: nothing to push or pull
TOUCH_M = 0.05  # outlines this close touch: no wall can stand between them
CLEAR_M = 0.05  # an obstacle this close to the shared stretch closes that part of it


def openings(spaces: Sequence[Space], obstacles: Iterable[tuple[str | None, Footprint]], *, min_width_m: float,
             touch_m: float = TOUCH_M) -> list[Door]:
    """The openings between ``spaces``: one per free stretch at least ``min_width_m`` long along
    which two spaces of one storey touch; ``obstacles`` are ``(storey, footprint)`` of the walls,
    columns and windows, which close the stretches they stand on.

    >>> from shapely.geometry import box
    >>> a, b = Space("a", "1", "Office", "L0", box(0, 0, 4, 4)), Space("b", "2", "Hall", "L0", box(4, 0, 8, 4))
    >>> [(d.spaces, d.centre, d.width_m) for d in openings([a, b], [], min_width_m=0.63)]
    [(('a', 'b'), (4.0, 2.0), 4.0)]
    >>> wall = ("L0", box(3.9, 0, 4.1, 3))  # a wall over the first 3 m leaves 1 m, less 5 cm kept clear of it
    >>> [(d.centre, round(d.width_m, 2)) for d in openings([a, b], [wall], min_width_m=0.63)]
    [((4.0, 3.55), 0.95)]
    """
    by_storey: dict[str | None, list[Footprint]] = {}
    for storey, footprint in obstacles:
        by_storey.setdefault(storey, []).append(footprint)
    found: list[Door] = []
    for storey in dict.fromkeys(s.storey for s in spaces):
        on_storey = [s for s in spaces if s.storey == storey]
        walls = [w.buffer(CLEAR_M) for w in by_storey.get(storey, [])]
        walls_tree = STRtree(walls)
        tree = STRtree([s.footprint for s in on_storey])
        for i, a in enumerate(on_storey):
            for j in sorted(int(k) for k in tree.query(a.footprint.buffer(touch_m))):
                if j > i:
                    found += _openings_between(a, on_storey[j], walls, walls_tree, min_width_m, touch_m)
    return found


def _openings_between(a: Space, b: Space, walls: list, walls_tree: STRtree, min_width_m: float,
                      touch_m: float) -> list[Door]:
    shared = a.footprint.boundary.intersection(b.footprint.buffer(touch_m))
    near = walls_tree.query(shared) if not shared.is_empty else []
    if len(near):  # only the obstacles by this stretch close it
        shared = shared.difference(shapely.union_all([walls[int(k)] for k in near]))
    lines = _lines(shared)  # an intersection may hold points too (outlines that only cross)
    merged = shapely.line_merge(MultiLineString(lines)) if lines else shared
    pieces = [p for p in _lines(merged) if _width_m(p) >= min_width_m]
    return [_opening(a, b, piece, k) for k, piece in enumerate(pieces)]


def _width_m(piece: LineString) -> float:
    """How wide a way the stretch leaves: from end to end (the bits of the outline that turn the
    corner within ``touch_m`` of the other space do not widen it)."""
    (x0, y0), (x1, y1) = piece.coords[0], piece.coords[-1]
    return math.hypot(x1 - x0, y1 - y0)


def _lines(geometry) -> list[LineString]:
    if geometry.is_empty:
        return []
    if isinstance(geometry, LineString):
        return [geometry]
    return [g for part in getattr(geometry, "geoms", []) for g in _lines(part)]


def _opening(a: Space, b: Space, piece: LineString, k: int) -> Door:
    middle = piece.interpolate(0.5, normalized=True)
    (x0, y0), (x1, y1) = piece.coords[0], piece.coords[-1]
    width = _width_m(piece)
    normal = (-(y1 - y0) / width, (x1 - x0) / width)  # across the stretch; which way does not matter
    return Door(f"open:{a.id}:{b.id}:{k}", "opening", a.storey, (round(middle.x, 4), round(middle.y, 4)),
                round(width, 4), 2.1, normal, OPENING, (a.id, b.id), LinkSource.OPEN_PLAN,
                wall_thickness_m=0.0, footprint=piece.buffer(TOUCH_M, cap_style="flat"))
