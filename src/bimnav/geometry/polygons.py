"""Functions on shapely polygons, the footprint type of every building element."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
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


@dataclass(frozen=True)
class WallHole:
    """An opening in a wall that nothing fills: its plan and heights (metres, world) and, where it is no
    vertical extrusion (whose plan is exact at every height), its closed mesh's triangles, 9 floats each.

    >>> box = WallHole(Polygon([(0, 0), (1, 0), (1, 0.2), (0, 0.2)]), 0.0, 2.0)
    >>> box.section(1.0).area, box.section(2.5).is_empty
    (0.2, True)
    """

    footprint: Footprint
    z_min_m: float
    z_max_m: float
    triangles: tuple[float, ...] = ()

    def section(self, z_m: float) -> Footprint:
        """Its plan at height ``z_m``: the plan where the hole spans that height, or the section of its
        triangles there (an opening following a ramp is narrower at a height than its plan)."""
        if not self.z_min_m < z_m < self.z_max_m:
            return Polygon()
        if not self.triangles:
            return self.footprint
        return section_of_mesh(np.asarray(self.triangles, dtype=float).reshape(-1, 3, 3), z_m)


def section_of_mesh(triangles: np.ndarray, z_m: float) -> Footprint:
    """The plan of a closed mesh (M×3×3 triangles) cut at height ``z_m``: the polygons its triangles'
    crossings of that plane bound (each crossing point from an edge's ends in one order, snapped to a
    micrometre, so that the triangles on either side of an edge meet at one point)."""
    above = triangles[:, :, 2] > z_m
    crossing = above.any(axis=1) & ~above.all(axis=1)
    lines = []
    for tri, up in zip(triangles[crossing], above[crossing]):
        points = []
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if up[i] != up[j]:
                a, b = sorted((tuple(tri[i]), tuple(tri[j])))
                t = (z_m - a[2]) / (b[2] - a[2])
                points.append((a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t))
        if len(points) == 2:
            lines.append(shapely.LineString(points))
    if not lines:
        return Polygon()
    noded = shapely.set_precision(shapely.union_all(lines), 1e-6)
    return as_polygon(shapely.union_all(list(shapely.get_parts(shapely.polygonize(shapely.get_parts(noded))))))
