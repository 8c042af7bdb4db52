"""Functions on shapely polygons, the footprint type of every building element."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TypeAlias

import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

Footprint: TypeAlias = Polygon | MultiPolygon


def as_polygon(geometry: BaseGeometry) -> Footprint:
    """Keep only the areal part of ``geometry`` (a union can leave slivers of lines and points)."""
    if isinstance(geometry, (Polygon, MultiPolygon)):
        return geometry
    parts = [g for g in getattr(geometry, "geoms", []) if isinstance(g, (Polygon, MultiPolygon))]
    polygons: list[Polygon] = []
    for part in parts:
        polygons.extend(part.geoms if isinstance(part, MultiPolygon) else [part])
    if not polygons:
        return Polygon()
    return polygons[0] if len(polygons) == 1 else MultiPolygon(polygons)


def union_footprints(footprints: Iterable[BaseGeometry]) -> Footprint:
    """Union of footprints, repaired and reduced to its areal part.

    >>> from shapely.geometry import box
    >>> union = union_footprints([box(0, 0, 1, 1), box(1, 0, 2, 1), box(5, 0, 6, 1), None])
    >>> union.geom_type, union.area, len(polygon_parts(union))  # the touching two merge
    ('MultiPolygon', 3.0, 2)
    """
    geoms = [shapely.make_valid(g) for g in footprints if g is not None and not g.is_empty]
    if not geoms:
        return Polygon()
    return as_polygon(shapely.union_all(geoms))


def polygon_to_coords(footprint: Footprint) -> list[list[tuple[float, float]]]:
    """Exterior rings of a (multi)polygon as lists of ``(x, y)`` (JSON arrays).

    >>> from shapely.geometry import box
    >>> polygon_to_coords(box(0, 0, 1, 1))
    [[(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0), (1.0, 0.0)]]
    """
    polygons: Sequence[Polygon] = footprint.geoms if isinstance(footprint, MultiPolygon) else [footprint]
    return [[(round(x, 4), round(y, 4)) for x, y in p.exterior.coords] for p in polygons if not p.is_empty]


def polygon_parts(footprint: Footprint) -> list[Polygon]:
    """The polygons of a footprint (one for a Polygon, each part of a MultiPolygon)."""
    if isinstance(footprint, MultiPolygon):
        return list(footprint.geoms)
    return [footprint] if isinstance(footprint, Polygon) and not footprint.is_empty else []
