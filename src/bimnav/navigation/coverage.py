"""Coverage bookkeeping: the floor the lidar has seen, and the rooms it has seen enough of."""

from __future__ import annotations

import numpy as np

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, RoomIndex, mark_seen
from bimnav.navigation.site import Site

SCANS_PER_CHECK = 10  # the rooms are checked once a second at the lidar's 10 Hz


class Coverage:
    """Marks the free cells each scan's beams cross; a room whose floor is seen to ``scanned_share``
    is marked scanned on the site (once per room)."""

    def __init__(self, grid: OccupancyGrid, rooms: RoomIndex, site: Site, *, scanned_share: float):
        self.grid, self.rooms, self.site, self.scanned_share = grid, rooms, site, scanned_share
        self.seen = np.zeros(grid.frame.shape, bool)
        self._free = ~(grid.occupied | grid.unknown)
        self._scanned: set[int] = set()
        self._scans = 0

    @property
    def explored_m2(self) -> float:
        return float(self.seen.sum()) * self.grid.frame.resolution_m ** 2

    def observe(self, pose: Pose2D, scan: LaserScan, now_s: float) -> None:
        mark_seen(self.seen, self._free, self.grid.frame, pose.x_m, pose.y_m, scan.angles_rad + pose.yaw_rad,
                  scan.ranges_m, scan.range_max_m)
        self._scans += 1
        if self._scans < SCANS_PER_CHECK:
            return
        self._scans = 0
        of = self.rooms.of
        seen = np.bincount(of[self.seen & (of >= 0)], minlength=len(self.rooms.spaces))
        for i in np.nonzero(seen >= self.scanned_share * np.maximum(self.rooms.cells, 1))[0]:
            if int(i) not in self._scanned:
                self._scanned.add(int(i))
                self.site.mark_scanned(self.rooms.spaces[int(i)].id, now_s)
