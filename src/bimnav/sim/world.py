"""The simulated world: the BIM's walls and glass on a grid, plus what the BIM lacks."""

from __future__ import annotations

import hashlib
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import box

from bimnav.building import Building
from bimnav.building.kept import kept
from bimnav.building.robot_spec import JACKAL
from bimnav.building.scenario import Beacon, Box, Walker
from bimnav.geometry.polygons import Footprint
from bimnav.grid import OccupancyGrid, rasterize
from bimnav.sim._raycast import FREE, GLASS, WALL, cast, move_discs
from bimnav.sim.surfaces import Surfaces, build_surfaces, no_surfaces, pane_normal_angle

WALKER_GAP_M = 0.1  # a walker keeps this clear of the robot's footprint circle


@dataclass
class SimWorld:
    """Cells as FREE, WALL or GLASS in the frame of the storey's occupancy grid.

    ``static`` holds the BIM (walls, glass) and the boxes; outside the building is open air, where
    a beam returns nothing; ``heights`` the obstacle height per cell (walls: inf), for radio paths;
    ``cells`` adds the walkers where they are now. ``glass_normal`` is each glass cell's surface
    normal angle, for the lidar's glass model; ``surfaces`` the walls' and panes' exact outlines the
    lidar meets (:mod:`bimnav.sim.surfaces`; without them it meets the cells). A walker about to step
    into the robot waits where it stands until its way is clear (people on a site do not walk into a
    robot; the robot driving into one is a collision): its walk resumes from where it stopped.
    """

    building: Building
    grid: OccupancyGrid
    static: np.ndarray
    glass_normal: np.ndarray
    heights: np.ndarray
    boxes: tuple[Box, ...] = ()
    walkers: list[Walker] = field(default_factory=list)
    beacons: tuple[Beacon, ...] = ()
    surfaces: Surfaces | None = None

    def __post_init__(self) -> None:
        self.cells = self.static.copy()
        # each walker's disc, as cell offsets from its centre cell (they depend on its radius only)
        res = self.resolution_m
        offsets = []
        for walker in self.walkers:
            n = int(np.ceil(walker.radius_m / res))
            dr, dc = np.mgrid[-n:n + 1, -n:n + 1]
            disc = (dr * dr + dc * dc) * res ** 2 <= walker.radius_m ** 2
            offsets.append((dr[disc], dc[disc]))
        self._disc_rows = np.concatenate([o[0] for o in offsets]).astype(np.int64) if offsets else np.zeros(0, np.int64)
        self._disc_cols = np.concatenate([o[1] for o in offsets]).astype(np.int64) if offsets else np.zeros(0, np.int64)
        self._disc_of = np.cumsum([0] + [len(o[0]) for o in offsets]).astype(np.int64)
        self._centres: tuple[int, ...] | None = None  # the walkers' centre cells now painted on ``cells``
        self._waited_s = [0.0] * len(self.walkers)  # how long each walker has waited for the robot so far
        self._at: list[tuple[float, float] | None] = [None] * len(self.walkers)
        self._time_s: float | None = None

    @property
    def resolution_m(self) -> float:
        return self.grid.frame.resolution_m

    def local(self, x: float, y: float) -> tuple[float, float]:
        """World metres → metres from the grid's origin (what the compiled kernels take)."""
        return (x - self.grid.frame.origin_x_m, y - self.grid.frame.origin_y_m)

    def cast(self, x: float, y: float, angles: np.ndarray, max_range_m: float, draws: np.ndarray,
             glass_model: tuple[float, float, float, float, float], *, faces: bool) -> np.ndarray:
        """The lidar's ranges from ``(x, y)`` (grid frame, :meth:`local`) along ``angles``: ``_raycast.cast``
        on this world's cells, and with ``faces`` on its surfaces (the walls' faces at the lidar's height;
        without, a beam stops where it enters a cell that is not FREE, where the grid's walls begin);
        ``glass_model`` its last five arguments, in its order."""
        s = self.surfaces if faces and self.surfaces is not None else no_surfaces(self.static.shape)
        return cast(self.cells, self.static, s.exact, self.glass_normal, s.segments, s.glass, s.normal, s.cell_start,
                    s.cell_segments, x, y, self.resolution_m, angles, max_range_m, draws, *glass_model)

    def walker_position(self, index: int) -> tuple[float, float]:
        """Where walker ``index`` stands now (after the last :meth:`update`)."""
        at = self._at[index]
        return self.walkers[index].position(0.0) if at is None else at

    def update(self, time_s: float, robot: tuple[float, float, float] | None = None) -> None:
        """Move the walkers to where they are at ``time_s``; with ``robot`` (its centre and the radius
        round its footprint), a walker whose next step closes within :data:`WALKER_GAP_M` of it waits."""
        if not self.walkers:
            return
        frame = self.grid.frame
        cells: list[int] = []
        dt = 0.0 if self._time_s is None else max(time_s - self._time_s, 0.0)
        self._time_s = time_s
        for i, walker in enumerate(self.walkers):
            x, y = walker.position(time_s - self._waited_s[i])
            at = self._at[i]
            if robot is not None and at is not None:
                rx, ry, radius = robot
                reach = walker.radius_m + radius + WALKER_GAP_M
                if math.hypot(x - rx, y - ry) < min(reach, math.hypot(at[0] - rx, at[1] - ry)):
                    self._waited_s[i] += dt  # the step would close on the robot: stay
                    x, y = at
            self._at[i] = (x, y)
            # frame.to_cell(x, y), without its numpy scalars
            cells.append(_index((y - frame.origin_y_m) / frame.resolution_m, frame.rows))
            cells.append(_index((x - frame.origin_x_m) / frame.resolution_m, frame.cols))
        centres = tuple(cells)
        if centres == self._centres:
            return  # every walker on the same cell: the same discs
        new = np.array(centres, np.int64).reshape(-1, 2)
        old = new[:0] if self._centres is None else np.array(self._centres, np.int64).reshape(-1, 2)
        move_discs(self.cells, self.static, old[:, 0], old[:, 1], new[:, 0], new[:, 1], self._disc_rows,
                   self._disc_cols, self._disc_of)
        self._centres = centres


def _index(value: float, size: int) -> int:
    """``bimnav.grid.frame._index`` in plain floats: the cell index of a coordinate in cell units,
    -1 for one not finite, clamped to just outside the grid."""
    if not math.isfinite(value):
        return -1
    return math.floor(min(max(value, -1.0), float(size)))


def build_world(building: Building, grid: OccupancyGrid, *, boxes=(), walkers=(), beacons=(),
                lidar_height_m: float = JACKAL.lidar_height_m) -> SimWorld:
    glass = [w for w in building.walls if w.is_glass and w.storey == grid.storey] + [
        w for w in building.windows if w.storey == grid.storey]
    # what the cells are made from: the grid's walls, the panes and the boxes (a twin of the same
    # storey is made again and again: each mission, each test on the demo building)
    # and what the lidar meets beside the grid: the elements of other storeys that stand through its plane
    key: tuple | None = (grid.frame, hashlib.blake2b(np.packbits(grid.occupied).tobytes(), digest_size=20).digest(),
           tuple(element.footprint.wkb for element in glass), tuple(boxes), float(lidar_height_m),
           tuple(f.wkb for f in _through(building, grid, lidar_height_m)))
    try:
        hash(key)
    except TypeError:  # boxes that cannot be keys: made afresh
        key = None
    with _WORLDS_LOCK:
        made = None if key is None else _WORLDS.get(key)
        if key is not None and made is not None:
            _WORLDS.move_to_end(key)
    if made is None:
        def make() -> tuple:
            cells = _world_cells(grid, glass, boxes)
            return (*cells, build_surfaces(building, grid, glass, cells[0], height_m=lidar_height_m))
        # and in the next process that opens the same building from the building cache
        made = make() if key is None else kept("sim world", building, key, make)
        with _WORLDS_LOCK:
            if key is not None:
                _WORLDS[key] = made
            while len(_WORLDS) > _WORLDS_KEPT:
                _WORLDS.popitem(last=False)
    static, normals, heights = (a.copy() for a in made[:3])
    return SimWorld(building, grid, static, normals, heights, tuple(boxes), list(walkers), tuple(beacons), made[3])


def _through(building: Building, grid: OccupancyGrid, height_m: float) -> list[Footprint]:
    """The footprints of the walls, columns and windows of the storeys other than ``grid``'s that meet the
    plane ``height_m`` above its floor."""
    z = (building.storey(grid.storey).elevation_m if grid.storey is not None else 0.0) + height_m
    elements: list = [*building.walls, *building.columns, *building.windows]
    return [e.footprint for e in elements if e.storey not in (grid.storey, None) and e.z_min_m < z < e.z_max_m]


_WORLDS: OrderedDict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray, Surfaces]] = OrderedDict()
_WORLDS_LOCK = threading.Lock()
_WORLDS_KEPT = 8


def _world_cells(grid: OccupancyGrid, glass, boxes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The static cells (FREE, WALL, GLASS), the panes' normals and the obstacle heights of a world."""
    frame = grid.frame
    static = np.where(grid.occupied, WALL, FREE).astype(np.uint8)
    normals = np.zeros(frame.shape)
    for element in glass:
        cells = np.nonzero(rasterize(frame, [element.footprint], touching=True) & grid.occupied)
        static[cells] = GLASS
        normals[cells] = pane_normal_angle(element.footprint)
    heights = np.where(static != FREE, np.inf, 0.0)
    for item in boxes:
        (cx, cy), (sx, sy) = item.centre, item.size_m
        covered = rasterize(frame, [box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)], touching=True)
        static[covered] = WALL
        heights[covered] = item.height_m
    return static, normals, heights

