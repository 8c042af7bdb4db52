"""Coverage bookkeeping: the floor the lidar has seen, and the rooms it has seen enough of."""

from __future__ import annotations

import math

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.grid._kernels import mark_seen_rooms_kernel
from bimnav.navigation.site import Site

SCANS_PER_CHECK = 10  # the rooms are checked once a second at the lidar's 10 Hz


class Coverage:
    """Marks the free cells each scan's beams cross within ``range_m`` of the lidar; a room whose floor is
    seen to ``scanned_share`` is marked scanned on the site (once per room).

    It counts the cells seen per room as it marks them, and keeps the free cells not yet seen, so that
    neither a scan nor the rooms' check reads the whole grid. :attr:`seen` is the floor seen; whoever
    takes it may change it (forget the coverage so far, say): the counts are made again from it then.
    """

    def __init__(self, grid: OccupancyGrid, rooms: RoomIndex, site: Site, *, scanned_share: float,
                 range_m: float = math.inf):
        self.grid, self.rooms, self.site, self.scanned_share, self.range_m = grid, rooms, site, scanned_share, range_m
        self._seen = np.zeros(grid.frame.shape, bool)
        self._free = ~(grid.occupied | grid.unknown)
        self._of = np.ascontiguousarray(rooms.of, dtype=np.int32)
        self._recount()
        self._scanned: set[int] = set()
        self._scans = 0

    @property
    def seen(self) -> np.ndarray:
        """The cells seen (the array itself: changing it changes the coverage)."""
        self._handed_out = True
        return self._seen

    @property
    def explored_m2(self) -> float:
        return float(self._seen.sum()) * self.grid.frame.resolution_m ** 2

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        """Mark what ``scan`` (None: no new sweep) saw from ``pose``; once a second, the rooms seen enough."""
        if scan is None:
            return
        if self._handed_out:
            self._recount()
        frame = self.grid.frame
        mark_seen_rooms_kernel(self._todo, self._seen, self._of, self._room_seen, pose.x_m - frame.origin_x_m,
                               pose.y_m - frame.origin_y_m, frame.resolution_m,
                               np.ascontiguousarray(scan.angles_rad + pose.yaw_rad, dtype=float),
                               np.ascontiguousarray(scan.ranges_m, dtype=float), min(scan.range_max_m, self.range_m))
        self._scans += 1
        if self._scans < SCANS_PER_CHECK:
            return
        self._scans = 0
        seen = self._room_seen
        for i in np.nonzero(seen >= self.scanned_share * np.maximum(self.rooms.cells, 1))[0]:
            if int(i) not in self._scanned:
                self._scanned.add(int(i))
                self.site.mark_scanned(self.rooms.spaces[int(i)].id, now_s)

    def settle(self, now_s: float) -> None:
        """Nothing waits: the rooms are marked as their floor is seen."""

    def _recount(self) -> None:
        """The free cells not yet seen and the cells seen per room, from :attr:`seen` as it is."""
        of = self._of
        self._todo = self._free & ~self._seen
        self._room_seen = np.bincount(of[self._seen & (of >= 0)], minlength=len(self.rooms.spaces)).astype(np.int64)
        self._handed_out = False
