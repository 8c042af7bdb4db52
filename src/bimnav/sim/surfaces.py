"""The exact outlines the simulated lidar meets: the BIM's walls and glass at the lidar's height as line
segments, indexed by cell.

A storey's grid marks every cell a wall touches (``rasterize(..., touching=True)``), and every element in the
robot's whole obstacle band, so a beam stopped where it enters a wall's first cell comes back up to a cell and
a half short of the wall's face (some 5 cm on a 5 cm grid), and stops at a window whose sill is above the
lidar. The lidar casts on outlines instead: the footprints of what meets the plane of its beams
(:func:`bimnav.grid.obstacle_footprints` at that one height, of whatever storey: a column the model files on
the ground floor that stands through this one is met too; each wall as its body is at that height: cut by a
ramp's sloped plane, its holes that no door or window fills cut out, as a curtain wall's opening in its wall),
less the doors' openings the grid carved (the
doorways' jambs are faces then), with the glass (curtain-wall panels, windows) at that height cut out of the
walls as panes of their own. Each segment is listed in every cell it crosses, so that a beam walking the
grid tests only the few segments of the cells it passes.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from bimnav.building import Building
from bimnav.building.model import LinkSource
from bimnav.grid import OccupancyGrid, obstacle_footprints
from bimnav.grid.occupancy import door_opening

_EMPTY = shapely.geometry.Polygon()


@dataclass(frozen=True)
class Surfaces:
    """Segments in the grid's cell units (``x0, y0, x1, y1`` from the grid's origin, divided by its
    resolution), whether each is glass and its pane's normal angle; ``cell_start`` / ``cell_segments``
    list the segments of each cell (``row * cols + col``) as a CSR index; ``exact`` marks the cells whose
    kind the segments explain (the others, a box or a closed door's cells off the walls, a beam stops at as it
    enters them)."""

    segments: np.ndarray
    glass: np.ndarray
    normal: np.ndarray
    cell_start: np.ndarray
    cell_segments: np.ndarray
    exact: np.ndarray


def build_surfaces(building: Building, grid: OccupancyGrid, glass: Sequence, static: np.ndarray, *,
                   height_m: float) -> Surfaces:
    """The outlines of what meets the plane ``height_m`` above the floor of ``grid``'s storey, its open
    doorways cut out and the panes of ``glass`` (elements with a ``footprint`` and a height range) at that
    height cut out as panes; ``static`` the world's cells (FREE 0)."""
    frame = grid.frame
    z = (building.storey(grid.storey).elevation_m if grid.storey is not None else 0.0) + height_m
    obstacles = [f for f in obstacle_footprints(building, grid.storey, z, z, every_storey=True, sections=True)
                 if f is not None and not f.is_empty]
    glass = [g for g in glass if g.z_min_m <= z + 1e-6 and g.z_max_m > z + 1e-6]  # as obstacle_footprints
    doors = [d for d in building.passages if d.id in grid.door_cells]
    # a hole in a wall the model has as a doorway is cut as its wall's hole (its section at this height: one
    # that follows a ramp is narrower than its opening), not as the door's opening
    holed = {w.id for w in building.walls if w.holes}
    openings = [door_opening(d) for d in doors if d.id not in grid.closed_doors
                and not (d.link_source is LinkSource.WALL_OPENING and d.host_wall in holed)]
    # a closed door is its leaf: the door's own footprint (else its opening) in the wall
    obstacles += [d.footprint if d.footprint is not None else door_opening(d) for d in doors if d.id in grid.closed_doors]
    solid = shapely.union_all(obstacles) if obstacles else _EMPTY
    cut = shapely.union_all(openings) if openings else _EMPTY
    panes = [(shapely.difference(shapely.intersection(g.footprint, solid), cut), pane_normal_angle(g.footprint))
             for g in glass if g.footprint is not None and not g.footprint.is_empty]
    panes_union = shapely.union_all([p for p, _ in panes]) if panes else _EMPTY
    walls = shapely.difference(shapely.difference(solid, panes_union), cut)
    parts = [_segments(walls)] + [_segments(p) for p, _ in panes]
    kinds = [np.zeros(len(parts[0]), bool)] + [np.ones(len(s), bool) for s in parts[1:]]
    normals = [np.zeros(len(parts[0]))] + [np.full(len(s), n) for s, (_, n) in zip(parts[1:], panes)]
    segments = np.concatenate(parts) if parts else np.zeros((0, 4))
    segments = (segments - [frame.origin_x_m, frame.origin_y_m] * 2) / frame.resolution_m
    start, listed = _index(segments, frame.rows, frame.cols)
    # what the grid holds (walls, doors closed, whatever their height) the outlines say; what the world adds
    # to it (boxes) they do not
    exact = grid.occupied | (static == 0)
    return Surfaces(np.ascontiguousarray(segments), np.concatenate(kinds), np.concatenate(normals), start, listed,
                    exact)


@functools.lru_cache(maxsize=4)
def no_surfaces(shape: tuple[int, int]) -> Surfaces:
    """None: a beam meets every cell that is not FREE where it enters it (one per grid shape: its index
    is a grid's size, read by every cast)."""
    return Surfaces(np.zeros((0, 4)), np.zeros(0, bool), np.zeros(0), np.zeros(shape[0] * shape[1] + 1, np.int64),
                    np.zeros(0, np.int32), np.zeros(shape, bool))


def _segments(geometry: BaseGeometry) -> np.ndarray:
    """Every edge of the rings of ``geometry``'s polygons, N×4 (``x0, y0, x1, y1``, metres)."""
    polygons = [g for g in shapely.get_parts(geometry) if g.geom_type == "Polygon" and not g.is_empty]
    rings: Iterable = shapely.get_rings(np.array(polygons, dtype=object)) if polygons else []
    out = [np.column_stack([c[:-1], c[1:]]) for c in (shapely.get_coordinates(r) for r in rings) if len(c) > 1]
    return np.concatenate(out) if out else np.zeros((0, 4))


def _index(segments: np.ndarray, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """The CSR index of the cells each segment (cell units) crosses: sampled every quarter cell, each sample
    shifted by a little more than an eighth of a cell each way (every point of the segment lies within an
    eighth of a sample, so each cell it crosses holds one of the shifted samples; a few neighbours more)."""
    if not len(segments):
        return np.zeros(rows * cols + 1, np.int64), np.zeros(0, np.int32)
    lengths = np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1])
    counts = np.ceil(lengths * 4).astype(np.int64) + 1
    owner = np.repeat(np.arange(len(segments)), counts)
    first = np.cumsum(counts) - counts
    f = (np.arange(owner.size) - first[owner]) / np.maximum(counts[owner] - 1, 1)
    x = segments[owner, 0] + (segments[owner, 2] - segments[owner, 0]) * f
    y = segments[owner, 1] + (segments[owner, 3] - segments[owner, 1]) * f
    eps = 0.13
    cells, owners = [], []
    for dx in (-eps, eps):
        for dy in (-eps, eps):
            cx, cy = np.floor(x + dx).astype(np.int64), np.floor(y + dy).astype(np.int64)
            inside = (cx >= 0) & (cy >= 0) & (cx < cols) & (cy < rows)
            cells.append(cy[inside] * cols + cx[inside])
            owners.append(owner[inside])
    # each (cell, segment) once, by cell then segment: one integer each, as a 1-D sort is many times a 2-D one's speed
    keys = np.unique(np.concatenate(cells) * len(segments) + np.concatenate(owners))
    cell, listed = np.divmod(keys, len(segments))
    start = np.zeros(rows * cols + 1, np.int64)
    np.add.at(start, cell + 1, 1)
    return np.cumsum(start), listed.astype(np.int32)


def pane_normal_angle(footprint) -> float:
    """The normal of a pane: perpendicular to the long side of its minimum rotated rectangle."""
    coords = list(footprint.minimum_rotated_rectangle.exterior.coords)
    (x0, y0), (x1, y1), (x2, y2) = coords[:3]
    if math.hypot(x1 - x0, y1 - y0) >= math.hypot(x2 - x1, y2 - y1):
        along = math.atan2(y1 - y0, x1 - x0)
    else:
        along = math.atan2(y2 - y1, x2 - x1)
    return along + math.pi / 2
