"""What bounds a space: the materials of the walls along it and how much of it is glass.

Derived from geometry alone (space footprints against wall, curtain-wall and window
footprints of the same storey), so it works the same on models with and without space
boundaries. An element bounds a stretch of the space outline when it lies within ``reach``
of it and runs alongside it: a space is usually drawn to the wall faces, and a window sits
somewhere inside the wall's thickness; a wall that meets the outline end-on, at a corner,
does not bound it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely import STRtree
from shapely.geometry import LineString

from bimnav.geometry.polygons import Footprint

WALL_REACH_M = 0.25
GLASS_REACH_M = 0.35
MIN_SHARED_LENGTH_M = 0.5  # shorter contacts are ends of walls lined up with an edge
_ALONGSIDE_COS = 0.7  # an outline edge within 45° of an element's long axis runs alongside it
_ELONGATED = 3.0  # below this aspect ratio (a column) an element has no long axis


@dataclass(frozen=True)
class Boundary:
    """A bounding element's plan footprint, its materials and whether it is glass."""

    footprint: Footprint
    materials: tuple[str, ...]
    is_glass: bool

    # An element bounds a dozen spaces: its zone and axis are worked out once, not once per space.
    @cached_property
    def zone(self) -> Footprint:
        """The footprint grown by the element's reach."""
        return self.footprint.buffer(GLASS_REACH_M if self.is_glass else WALL_REACH_M)

    @cached_property
    def long_axis(self) -> tuple[float, float] | None:
        return _long_axis(self.footprint)


def bounding_summary(
    outline: Footprint, boundaries: Sequence[Boundary], tree: STRtree | None = None
) -> tuple[tuple[str, ...], float]:
    """``(materials, glazed_fraction)`` of a space footprint against the elements around it.

    ``materials`` lists, longest shared stretch first, the materials of elements that bound at
    least ``MIN_SHARED_LENGTH_M`` of the outline; ``glazed_fraction`` is the share of the
    outline (0–1) bounded by glass elements.

    >>> from shapely.geometry import box
    >>> bounding_summary(box(0, 0, 4, 3), [Boundary(box(0, -0.2, 4, 0), ("Glass",), True)])
    (('Glass',), 0.2857)
    """
    ring = outline.boundary
    if ring.is_empty or ring.length == 0:
        return (), 0.0
    edges = _edges(ring)
    tree = tree or STRtree([b.footprint for b in boundaries])
    shared: dict[str, float] = {}
    glazed_parts = []
    for i in tree.query(ring.buffer(GLASS_REACH_M)):
        element = boundaries[int(i)]
        contact = _contact(edges, element)
        length = sum(part.length for part in contact)  # pieces of distinct edges never overlap
        if length < MIN_SHARED_LENGTH_M:
            continue
        if element.is_glass:
            glazed_parts.extend(contact)
        for material in element.materials:
            shared[material] = shared.get(material, 0.0) + length
    glazed = 0.0
    if glazed_parts:
        glazed = min(1.0, shapely.union_all(glazed_parts).length / ring.length)
    materials = tuple(sorted(shared, key=lambda m: (-shared[m], m)))
    return materials, round(glazed, 4)


def _edges(ring) -> tuple[np.ndarray, np.ndarray]:
    """The outline's edges (an array of segments) and their unit directions (N×2)."""
    lines = getattr(ring, "geoms", [ring])
    out, directions = [], []
    for line in lines:
        coords = list(line.coords)
        for a, b in zip(coords, coords[1:]):
            length = math.dist(a, b)
            if length > 1e-9:
                out.append(LineString([a, b]))
                directions.append(((b[0] - a[0]) / length, (b[1] - a[1]) / length))
    return np.array(out, dtype=object), np.array(directions, dtype=float).reshape(-1, 2)


def _contact(edges: tuple[np.ndarray, np.ndarray], element: Boundary) -> list:
    """The stretches of the outline (one piece per edge) that run alongside the element within its reach."""
    (lines, directions), axis, zone = edges, element.long_axis, element.zone
    near = shapely.intersects(lines, zone)  # the edges all at once: thousands of spaces' outlines in a big model
    if axis is not None:
        near &= np.abs(directions[:, 0] * axis[0] + directions[:, 1] * axis[1]) >= _ALONGSIDE_COS
    return [p for p in shapely.intersection(lines[near], zone) if not p.is_empty]


def _long_axis(footprint: Footprint) -> tuple[float, float] | None:
    rectangle = footprint.minimum_rotated_rectangle
    coords = list(getattr(rectangle, "exterior", rectangle).coords)
    if len(coords) < 4:
        return None
    (x0, y0), (x1, y1), (x2, y2) = coords[:3]
    a, b = math.hypot(x1 - x0, y1 - y0), math.hypot(x2 - x1, y2 - y1)
    if min(a, b) == 0 or max(a, b) / min(a, b) < _ELONGATED:
        return None
    dx, dy = (x1 - x0, y1 - y0) if a >= b else (x2 - x1, y2 - y1)
    norm = math.hypot(dx, dy)
    return (dx / norm, dy / norm)
