"""The shapes the deviation checks reason about: the long axis and width of a footprint, newly seen
elements joined into objects, and the evidence and words a deviation resting on elements carries."""

from __future__ import annotations

import math

import numpy as np
from shapely import wkt

from bimnav.navigation.deviation_config import DeviationConfig


def axis(shape) -> tuple[tuple[float, float], tuple[float, float], float]:
    """The long axis of ``shape``'s minimum rotated rectangle: its start (the point of least projection,
    on the axis through the rectangle's middle), unit direction and length."""
    coords = np.asarray(shape.minimum_rotated_rectangle.exterior.coords)[:4]
    sides = np.diff(np.vstack([coords, coords[:1]]), axis=0)
    longest = sides[int(np.argmax(np.hypot(sides[:, 0], sides[:, 1])))]
    length = float(np.hypot(*longest))
    if length == 0.0:
        return (float(coords[0, 0]), float(coords[0, 1])), (1.0, 0.0), 0.0
    u = longest / length
    along = coords @ u
    centre = coords.mean(axis=0)
    start = centre + u * (along.min() - centre @ u)
    return (float(start[0]), float(start[1])), (float(u[0]), float(u[1])), length


def width(shape, u: tuple[float, float]) -> float:
    coords = np.asarray(shape.minimum_rotated_rectangle.exterior.coords)
    across = coords @ np.array([-u[1], u[0]])
    return float(across.max() - across.min())


def doubles_a_wall(outline, u: tuple[float, float], walls, within_m: float) -> bool:
    """Whether ``outline`` (long axis ``u``) lies along one of ``walls`` (``(footprint, axis_rad)`` each),
    parallel to it (within 15°) and mostly (half its area or more) within ``within_m`` of it: that wall,
    seen where the pose estimate's drift put it, not an element of its own."""
    heading = math.atan2(u[1], u[0])
    for footprint, axis_rad in walls:
        if abs(math.sin(heading - axis_rad)) > math.sin(math.radians(15)):
            continue
        near = footprint.buffer(within_m)
        if near.intersects(outline) and near.intersection(outline).area >= 0.5 * outline.area:
            return True
    return False


def wall_axes(walls) -> list[tuple[object, float]]:
    """Each of ``walls`` (:class:`bimnav.building.Wall`) as ``(footprint, axis_rad)``."""
    out = []
    for wall in walls:
        _, u, _ = axis(wall.footprint)
        out.append((wall.footprint, math.atan2(u[1], u[0])))
    return out


def groups(elements: list[dict], gap_m: float) -> list[list[dict]]:
    """The elements joined into groups of those within ``gap_m`` of one another (transitively)."""
    shapes = [wkt.loads(e["footprint_wkt"]) for e in elements]
    parent = list(range(len(elements)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(shapes)):
        for j in range(i + 1, len(shapes)):
            if shapes[i].distance(shapes[j]) <= gap_m:
                parent[root(i)] = root(j)
    joined: dict[int, list[dict]] = {}
    for i, element in enumerate(elements):
        joined.setdefault(root(i), []).append(element)
    return list(joined.values())


def element_evidence(group: list[dict]) -> dict:
    points = [[round(x, 3), round(y, 3)] for e in group
              for x, y in wkt.loads(e["footprint_wkt"]).exterior.coords[:-1]]
    return {"elements": sorted(e["id"] for e in group), "points": points,
            "scans": max(e["scans"] for e in group), "robot_poses": max(e["poses"] for e in group),
            "returns": sum(e["points"] for e in group)}


def element_words(group: list[dict]) -> str:
    return "; ".join(f"element {e['id']} returned in {e['scans']} scans from {e['poses']} robot poses "
                     f"({e['points']} returns)" for e in sorted(group, key=lambda e: e["id"]))


def sureness(group: list[dict], config: DeviationConfig) -> float:
    """How far the elements' evidence goes past the least that makes an element
    (:attr:`DeviationConfig.sure_scans`, :attr:`DeviationConfig.sure_poses`), in [0, 1]."""
    return round(max(min(1.0, e["scans"] / config.sure_scans) * min(1.0, e["poses"] / config.sure_poses)
                     for e in group), 3)
