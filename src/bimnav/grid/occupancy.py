"""Occupancy grids rasterized from the building, one per storey, with their layers.

- ``occupied``: walls, curtain-wall panels and mullions, columns, windows and stairs whose
  height range meets the robot's band (default 0.05–1.0 m above the storey floor). Door
  openings are carved free — wall footprints keep their openings closed, because whether a door
  is open is site state — and closed doors are filled again.
- ``unknown``: outside the building (outside every space and wall, holes filled).
- layers: ``keepout`` (spaces flagged as construction zones), ``glass_zone`` (cells within
  ``glass_distance_m`` of glass, where the lidar cannot be trusted), ``speed`` (a speed factor:
  slower near glass, in doorways and in keep-out zones).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import shapely
from PIL import Image, ImageDraw
from scipy import ndimage
from shapely.geometry import Polygon

from bimnav.building import Building, Door
from bimnav.building.kept import kept
from bimnav.building.robot_spec import JACKAL
from bimnav.errors import GridError
from bimnav.geometry.polygons import Footprint, section_of_mesh, union_footprints
from bimnav.grid.cache import PerObject
from bimnav.grid.frame import RESOLUTION_M, GridFrame

ROBOT_BAND_M = JACKAL.obstacle_band_m  # the default robot's; callers pass their robot's
SPEED_NEAR_GLASS = 0.6
SPEED_IN_DOORWAY = 0.5
SPEED_IN_KEEPOUT = 0.4
DOORWAY_RADIUS_M = 1.0
_RASTERS = PerObject(per_object=4)  # the grids rasterized from a building, by storey and options …
_RASTERS_MAX_CELLS = 4_000_000  # … up to a 100 m square at 5 cm (a 10,000² site grid is made every time)

# nav_msgs/OccupancyGrid's cell values, as ROS 2, MCAP and Foxglove carry a map: occupancy in percent, -1
# unknown
MAP_OCCUPIED, MAP_FREE, MAP_UNKNOWN = 100, 0, -1


def occupancy_percent(occupied: np.ndarray, unknown: np.ndarray | None = None) -> np.ndarray:
    """The int8 cells of a map message, ``[row, col]`` as the grid's: 100 occupied, -1 unknown (occupied
    wins), 0 free.

    >>> occupancy_percent(np.array([[True, False, False]]), np.array([[True, True, False]])).tolist()
    [[100, -1, 0]]
    """
    cells = np.full(occupied.shape, MAP_FREE, np.int8)
    if unknown is not None:
        cells[unknown] = MAP_UNKNOWN
    cells[occupied] = MAP_OCCUPIED
    return cells



@dataclass
class OccupancyGrid:
    """One storey's grid and its layers; arrays are indexed ``[row, col]`` (see GridFrame)."""

    frame: GridFrame
    storey: str | None
    occupied: np.ndarray
    unknown: np.ndarray
    keepout: np.ndarray
    glass_zone: np.ndarray
    speed: np.ndarray
    door_cells: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    closed_doors: set[str] = field(default_factory=set)

    @property
    def blocked(self) -> np.ndarray:
        """Cells a robot cannot be in: occupied or outside the building."""
        return self.occupied | self.unknown

    def set_door_closed(self, door_id: str, closed: bool = True) -> None:
        """Close (fill) or open (carve) a door's opening."""
        if door_id not in self.door_cells:
            raise GridError(f"door {door_id!r} has no opening on this grid")
        rows, cols = self.door_cells[door_id]
        self.occupied[rows, cols] = closed
        (self.closed_doors.add if closed else self.closed_doors.discard)(door_id)

    def set_keepout(self, footprints: Iterable[Footprint]) -> None:
        self.keepout = rasterize(self.frame, footprints)
        self.speed = _speed(self.frame, self.glass_zone, self.keepout, self.door_cells)

    def copy(self) -> OccupancyGrid:
        """A grid of its own: its layers copied (the doors' cells, never changed, are shared)."""
        return OccupancyGrid(self.frame, self.storey, self.occupied.copy(), self.unknown.copy(), self.keepout.copy(),
                             self.glass_zone.copy(), self.speed.copy(), dict(self.door_cells), set(self.closed_doors))


def build_occupancy_grid(
    building: Building,
    storey: str | None = None,
    *,
    resolution_m: float = RESOLUTION_M,
    band_m: tuple[float, float] = ROBOT_BAND_M,
    closed_doors: Iterable[str] = (),
    hazards: Iterable[str] = (),
    glass_distance_m: float = 2.5,
    padding_m: float = 1.0,
) -> OccupancyGrid:
    """Rasterize one storey of ``building`` (its id or name; default: the storey with most rooms).

    Each call returns a grid of its own; the rasterizing is done once per building, storey and
    options (a building is not changed once read), and copied after."""
    if resolution_m <= 0:
        raise GridError(f"resolution must be positive, got {resolution_m!r} m")
    storey_id, elevation = _pick_storey(building, storey)
    hazard_ids = tuple(sorted(set(hazards)))
    key = (storey_id, float(resolution_m), tuple(map(float, band_m)), hazard_ids, float(glass_distance_m),
           float(padding_m))
    grid = _RASTERS.get(building, key, lambda: kept("storey raster", building, key, lambda: _rasterized(
                            building, storey, storey_id, elevation, resolution_m, band_m, hazard_ids, glass_distance_m,
                            padding_m)),
                        keep=lambda made: made.occupied.size <= _RASTERS_MAX_CELLS).copy()
    for door_id in closed_doors:
        if door_id in grid.door_cells:
            grid.set_door_closed(door_id)
    return grid


def _rasterized(building: Building, storey: str | None, storey_id: str | None, elevation: float, resolution_m: float,
                band_m: tuple[float, float], hazard_ids: Sequence[str], glass_distance_m: float,
                padding_m: float) -> OccupancyGrid:
    low, high = elevation + band_m[0], elevation + band_m[1]

    def on_storey(element) -> bool:
        return element.storey == storey_id or element.storey is None

    def in_band(element) -> bool:
        return on_storey(element) and element.z_max_m > low and element.z_min_m < high

    obstacles = obstacle_footprints(building, storey_id, low, high)
    glass = [w.footprint for w in building.walls if w.is_glass and in_band(w)]
    glass += [w.footprint for w in building.windows if on_storey(w)]
    spaces = [s for s in building.spaces if s.storey == storey_id]
    doors = [d for d in building.passages if on_storey(d) and d.cuts_wall]
    openings = {d.id: door_opening(d) for d in doors}
    # The extent covers the whole storey, whatever the band: maps of one storey line up.
    everything = [s.footprint for s in spaces] + list(openings.values()) + obstacles + [
        w.footprint for w in building.walls if on_storey(w)]
    if not everything:
        raise GridError(f"storey {storey!r} has nothing to rasterize (no walls, spaces or doors)")
    frame = _frame(everything, resolution_m, padding_m)
    if frame.rows * frame.cols > 60_000_000:
        raise GridError(f"a {frame.rows}×{frame.cols} grid is too large: use a coarser resolution")

    occupied = rasterize(frame, obstacles, touching=True)
    door_cells: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for door_id, opening in openings.items():
        rows, cols = np.nonzero(rasterize(frame, [opening]))
        door_cells[door_id] = (rows, cols)
        occupied[rows, cols] = False
    unknown = ~_inside(frame, spaces, occupied, openings, obstacles) & ~occupied

    glass_zone = _near(rasterize(frame, glass, touching=True), resolution_m, glass_distance_m)
    keepout = rasterize(frame, [s.footprint for s in spaces if s.id in hazard_ids])
    return OccupancyGrid(frame, storey_id, occupied, unknown, keepout, glass_zone,
                         _speed(frame, glass_zone, keepout, door_cells), door_cells)


def obstacle_footprints(building: Building, storey_id: str | None, low_m: float, high_m: float, *,
                        every_storey: bool = False, sections: bool = False) -> list[Footprint]:
    """The footprints of what stands in the way on storey ``storey_id`` (or on none) between the heights
    ``low_m`` and ``high_m`` (metres, absolute): walls, columns and windows whose height range meets that
    band, and every stair, ramp and lift whole. A band of one height (``low_m == high_m``) is what meets a
    plane at that height. With ``every_storey`` the walls, columns and windows of the other storeys that
    meet the band count too: what stands there whatever storey the model files it on (a column from the
    ground to the roof, a wall of a double-height hall), as a 2-D lidar mounted at that height sees it."""
    def meets(element) -> bool:
        # a lidar's plane (sections) meets what begins at it (a transom's underside at the lidar's height, to a
        # micrometre), not what ends there
        if sections:
            heights = element.z_min_m <= high_m + _ON_PLANE_M and element.z_max_m > low_m + _ON_PLANE_M
        else:
            heights = element.z_max_m > low_m and element.z_min_m < high_m
        return (every_storey or element.storey == storey_id or element.storey is None) and heights

    found = [_cut(w, low_m, high_m) if sections else w.footprint for w in building.walls if meets(w)]
    found += [_cut(r, low_m, high_m) for r in building.railings if meets(r)] if sections else []
    found += [c.footprint for c in building.columns if meets(c)]
    found += [w.footprint for w in building.windows if meets(w)]
    return found + [v.footprint for v in building.vertical_connections if v.storey == storey_id or v.storey is None]


_ON_PLANE_M = 1e-6


def _cut(wall, low_m: float, high_m: float) -> Footprint:
    """The wall from ``low_m`` to ``high_m``: its footprint (the section of its body at both heights, where
    that is no upright prism) less what its holes leave open there (their sections at both heights)."""
    plan = wall.footprint
    if wall.triangles:
        body = np.asarray(wall.triangles, dtype=float).reshape(-1, 3, 3)
        plan = union_footprints([section_of_mesh(body, low_m), section_of_mesh(body, high_m)])
    through = [hole.section(low_m).intersection(hole.section(high_m)) for hole in wall.holes]
    through = [t for t in through if not t.is_empty]
    return plan.difference(union_footprints(through)) if through else plan


def _inside(frame: GridFrame, spaces, occupied: np.ndarray, openings: dict[str, Polygon], obstacles) -> np.ndarray:
    """The building's inside: its rooms, walls and doorways closed over small gaps and filled; a
    model without rooms, the hull of what it has."""
    if spaces:
        inside = rasterize(frame, [s.footprint for s in spaces]) | occupied | rasterize(frame, openings.values())
        inside = ndimage.binary_closing(inside, structure=np.ones((3, 3)), iterations=2)
    else:
        inside = rasterize(frame, [union_footprints(obstacles).convex_hull])
    return ndimage.binary_fill_holes(inside)


def _near(cells: np.ndarray, resolution_m: float, distance_m: float) -> np.ndarray:
    """The cells within ``distance_m`` of any of ``cells`` (none if there are none)."""
    if not cells.any():
        return np.zeros(cells.shape, bool)
    return ndimage.distance_transform_edt(~cells) * resolution_m <= distance_m


def door_opening(door: Door) -> Polygon:
    """The door's opening in plan: its width along the wall, the wall's thickness (and a cell) across."""
    cx, cy = door.centre
    nx, ny = door.normal
    ax, ay = ny, -nx
    half_w = door.width_m / 2
    half_d = door.wall_thickness_m / 2 + 0.1
    return Polygon([
        (cx - ax * half_w - nx * half_d, cy - ay * half_w - ny * half_d),
        (cx + ax * half_w - nx * half_d, cy + ay * half_w - ny * half_d),
        (cx + ax * half_w + nx * half_d, cy + ay * half_w + ny * half_d),
        (cx - ax * half_w + nx * half_d, cy - ay * half_w + ny * half_d),
    ])


def rasterize(frame: GridFrame, footprints: Iterable[Footprint], *, touching: bool = False) -> np.ndarray:
    """Boolean cells covered by footprints (scanline fill of each polygon, holes cut out).

    With ``touching``, every cell a footprint touches counts, not only those whose centre it
    covers: a 3 cm glass panel must not slip between the cell centres of a 5 cm grid.

    Each polygon's exterior is filled (outline included), then its holes are cleared, polygon after
    polygon in the footprints' order (a hole clears what earlier footprints filled too). The geometry
    work is done on all footprints at once (shapely 2's vectorised buffer, parts, rings, coordinates,
    one affine map to pixels in numpy); only PIL's fill of each ring is a call of its own.
    """
    image = Image.new("L", (frame.cols, frame.rows), 0)  # filled with 1, not 255: the bytes are the bools
    rings, fills = _rings(frame, footprints, touching)
    if rings:
        draw = ImageDraw.Draw(image).draw
        ink = {True: draw.draw_ink(1), False: draw.draw_ink(0)}
        polygon = draw.draw_polygon
        for ring, fill in zip(rings, fills):
            polygon(ring, ink[fill], 1)
    return np.array(image).view(bool)  # a copy: np.asarray's would be read-only


def _rings(frame: GridFrame, footprints: Iterable[Footprint], touching: bool) -> tuple[list[list[float]], list[bool]]:
    """The rings of the footprints' polygons in drawing order, each as a flat list ``[x0, y0, x1, y1, …]`` of
    pixel coordinates, and whether each is filled (an exterior) or cleared (a hole).

    A footprint's polygons are itself (a Polygon), its parts (a MultiPolygon), or none (None, empty, any
    other kind), after the half-cell buffer when ``touching``: ``polygon_parts`` (bimnav.geometry.polygons)
    of each in turn."""
    geoms = np.array([f for f in footprints if f is not None], dtype=object)
    if not len(geoms):
        return [], []
    geoms = geoms[~shapely.is_empty(geoms)]
    if touching:
        geoms = _buffered(geoms, frame.resolution_m / 2)
    kind = shapely.get_type_id(geoms)
    polygon, multi = shapely.GeometryType.POLYGON, shapely.GeometryType.MULTIPOLYGON
    geoms = geoms[((kind == polygon) & ~shapely.is_empty(geoms)) | (kind == multi)]
    parts = shapely.get_parts(geoms)
    rings, owner = shapely.get_rings(parts, return_index=True)
    if not len(rings):
        return [], []
    exterior = np.ones(len(rings), bool)
    exterior[1:] = owner[1:] != owner[:-1]
    coords = shapely.get_coordinates(rings)
    scale = 1.0 / frame.resolution_m
    # pixel (col, row) has its centre at integer coordinates in PIL
    xy = np.empty_like(coords)
    xy[:, 0] = (coords[:, 0] - frame.origin_x_m) * scale - 0.5
    xy[:, 1] = (coords[:, 1] - frame.origin_y_m) * scale - 0.5
    flat = xy.ravel().tolist()
    ends = np.cumsum(shapely.get_num_coordinates(rings)) * 2
    starts = np.concatenate(([0], ends[:-1]))
    return [flat[a:b] for a, b in zip(starts.tolist(), ends.tolist())], exterior.tolist()


def _buffered(geoms: np.ndarray, distance_m: float) -> np.ndarray:
    """``geom.buffer(distance_m, join_style="mitre")`` of each, vectorised; split over threads when there are
    many (shapely releases the GIL in GEOS, and each footprint's buffer is its own)."""
    workers = min(4, os.cpu_count() or 1, len(geoms) // 2000)
    if workers < 2:
        return shapely.buffer(geoms, distance_m, join_style="mitre")
    chunks = np.array_split(geoms, workers)
    with ThreadPoolExecutor(workers) as pool:
        done = list(pool.map(lambda chunk: shapely.buffer(chunk, distance_m, join_style="mitre"), chunks))
    return np.concatenate(done)


def _pick_storey(building: Building, storey: str | None) -> tuple[str | None, float]:
    if storey is not None:
        chosen = building.storey(storey)
        return chosen.id, chosen.elevation_m
    if not building.storeys:
        return None, 0.0
    rooms = {s.id: sum(1 for _ in building.spaces_on(s.id)) for s in building.storeys}
    walls = {s.id: sum(1 for w in building.walls if w.storey == s.id) for s in building.storeys}
    chosen = max(building.storeys, key=lambda s: (rooms[s.id], walls[s.id]))
    return chosen.id, chosen.elevation_m


def _frame(footprints: Sequence[Footprint], resolution_m: float, padding_m: float) -> GridFrame:
    bounds = np.array([f.bounds for f in footprints if not f.is_empty])
    x0, y0 = bounds[:, 0].min() - padding_m, bounds[:, 1].min() - padding_m
    x1, y1 = bounds[:, 2].max() + padding_m, bounds[:, 3].max() + padding_m
    # Snap the origin to the resolution, so that grids of one building line up.
    x0 = np.floor(x0 / resolution_m) * resolution_m
    y0 = np.floor(y0 / resolution_m) * resolution_m
    cols = int(np.ceil((x1 - x0) / resolution_m))
    rows = int(np.ceil((y1 - y0) / resolution_m))
    return GridFrame(float(x0), float(y0), resolution_m, rows, cols)


def _speed(frame: GridFrame, glass_zone: np.ndarray, keepout: np.ndarray, door_cells) -> np.ndarray:
    speed = np.ones(frame.shape, np.float32)
    speed[glass_zone] = SPEED_NEAR_GLASS
    near_door = np.zeros(frame.shape, bool)
    for rows, cols in door_cells.values():
        near_door[rows, cols] = True
    if near_door.any():
        reach = ndimage.distance_transform_edt(~near_door) * frame.resolution_m
        speed[reach <= DOORWAY_RADIUS_M] = np.minimum(speed[reach <= DOORWAY_RADIUS_M], SPEED_IN_DOORWAY)
    speed[keepout] = np.minimum(speed[keepout], SPEED_IN_KEEPOUT)
    return speed
