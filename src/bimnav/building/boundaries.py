"""What bounds a space: the materials of the walls along it and how much of it is glass.

Derived from geometry alone (space footprints against wall, curtain-wall and window
footprints of the same storey), so it works the same on models with and without space
boundaries. Walls are found within ``reach_m`` of the space outline: a space is usually drawn
to the wall faces, and a window sits somewhere inside the wall's thickness.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import shapely
from shapely import STRtree

from bimnav.geometry.polygons import Footprint

WALL_REACH_M = 0.25
GLASS_REACH_M = 0.4
MIN_SHARED_LENGTH_M = 0.8  # shorter contacts are walls meeting the outline end-on, at a corner


@dataclass(frozen=True)
class Boundary:
    """A bounding element's plan footprint, its materials and whether it is glass."""

    footprint: Footprint
    materials: tuple[str, ...]
    is_glass: bool


def bounding_summary(
    outline: Footprint, boundaries: Sequence[Boundary], tree: STRtree | None = None
) -> tuple[tuple[str, ...], float]:
    """``(materials, glazed_fraction)`` of a space footprint against the elements around it.

    ``materials`` lists, in order of shared length, the materials of walls sharing at least
    ``MIN_SHARED_LENGTH_M`` of the outline; ``glazed_fraction`` is the share of the outline
    (0–1) that runs along glass. ``tree`` may be a prebuilt STRtree over the footprints.
    """
    ring = outline.boundary
    if ring.is_empty or ring.length == 0:
        return (), 0.0
    tree = tree or STRtree([b.footprint for b in boundaries])
    shared: dict[str, float] = {}
    glass_zones = []
    for i in tree.query(ring.buffer(GLASS_REACH_M)):
        element = boundaries[int(i)]
        if element.is_glass:
            glass_zones.append(element.footprint.buffer(GLASS_REACH_M))
        length = ring.intersection(element.footprint.buffer(WALL_REACH_M)).length
        if length >= MIN_SHARED_LENGTH_M:
            for material in element.materials:
                shared[material] = shared.get(material, 0.0) + length
    glazed = 0.0
    if glass_zones:
        glazed = min(1.0, ring.intersection(shapely.union_all(glass_zones)).length / ring.length)
    materials = tuple(sorted(shared, key=lambda m: (-shared[m], m)))
    return materials, round(glazed, 4)
