"""As-built deviations: what the robot saw that contradicts the model, for the model's keepers.

The finder runs three checks, each its own module: a wall not built
(:mod:`bimnav.navigation.deviation_walls`, from the beams of the scans), a partition the model lacks
(:mod:`bimnav.navigation.deviation_partitions`) and a door found closed or blocked
(:mod:`bimnav.navigation.deviation_doors`, both from the newly seen elements of
:mod:`bimnav.navigation.element_finder`). Each deviation is written to the site
(:meth:`bimnav.navigation.site.Site.record_deviation`), which closes a blocked door to the planner;
one this finder recorded is cleared when its evidence no longer holds.
"""

from __future__ import annotations

from dataclasses import replace

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_doors import DoorCheck
from bimnav.navigation.deviation_partitions import PartitionCheck
from bimnav.navigation.deviation_record import DOOR_CLOSED, WALL_NOT_BUILT, Deviation
from bimnav.navigation.deviation_walls import WallCheck
from bimnav.navigation.element_finder import ElementFinder
from bimnav.navigation.site import Site

__all__ = ["DeviationConfig", "DeviationFinder"]


class DeviationFinder:
    """Takes in scans (at the robot's pose estimate); keeps ``site``'s deviations on ``grid``'s storey in
    step with what they and the site's newly seen elements show (``elements``, the finder of those: what
    its beams saw empty, for the doors)."""

    def __init__(self, site: Site, grid: OccupancyGrid, *, config: DeviationConfig = DeviationConfig(),
                 elements: ElementFinder | None = None):
        self.site, self.grid, self.config = site, grid, config
        bim = grid.occupied & ~site.element_cells(grid)  # the model's, without what the robot found
        for door, cells in grid.door_cells.items():  # as designed: every door open but those closed by hand
            if door not in site.store.closed_doors() and door not in site.planner.map.impassable:
                bim[cells] = False
        self.walls = WallCheck(site, grid, bim, config)
        self.partitions = PartitionCheck(site, grid, self.walls.walls, self.walls.axis_rad, config)
        self.doors = DoorCheck(site, grid, bim, config, elements)
        self._scans = 0
        self.mine: set[str] = set()  # the deviations this finder recorded

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        """Take in ``scan``, taken at ``pose`` at ``now_s`` (None: no new sweep)."""
        if scan is None:
            return
        self.walls.view_from(pose)
        self._scans += 1
        if self._scans % self.config.every == 0:
            self.walls.judge(pose, scan, now_s)
        if self._scans % self.config.check_every == 0:
            self.update(now_s)

    def settle(self, now_s: float) -> None:
        self.update(now_s)

    def deviations(self, now_s: float) -> tuple[dict[str, Deviation], set[str]]:
        """The deviations the evidence shows now, and the ids of walls it shows standing."""
        found, standing = self.walls.deviations(now_s)
        elements = [e for e in self.site.new_elements() if e["storey"] == self.grid.storey]
        leaves: set[str] = set()  # what stands across a doorway is the door, closed: no partition
        for deviation in self.doors.deviations(elements):
            found[deviation.id] = deviation
            if deviation.kind == DOOR_CLOSED:
                leaves.update(deviation.evidence["elements"])
        found.update(self.partitions.deviations(elements, leaves))
        return found, standing

    def update(self, now_s: float) -> None:
        """Record the deviations found or grown; clear those whose evidence no longer holds."""
        found, standing = self.deviations(now_s)
        element_ids = {e["id"] for e in self.site.new_elements()}
        for old in self.site.deviations():
            if old.storey != self.grid.storey or old.id in found:
                continue
            rests_on = old.evidence.get("elements")
            gone = old.id in standing or (old.id in self.mine and old.kind != WALL_NOT_BUILT) or \
                (rests_on is not None and not set(rests_on) & element_ids)
            if gone:
                self.mine.discard(old.id)
                self.site.clear_deviation(old.id)
        known = {d.id: d for d in self.site.deviations()}
        for key, deviation in found.items():
            previous = known.get(key)
            if previous is None or _changed(previous, deviation):
                if previous is not None:  # the first sighting stays the first
                    deviation = _with_first(deviation, previous.first_s)
                self.mine.add(key)
                self.site.record_deviation(deviation)


def _changed(old: Deviation, new: Deviation) -> bool:
    """Worth writing again: another place or kind, or the confidence or the evidence grown by much
    (not at every look: each write tells the site's subscribers)."""
    return (old.kind, old.global_ids, old.footprint_wkt) != (new.kind, new.global_ids, new.footprint_wkt) or \
        abs(old.confidence - new.confidence) >= 0.05 or new.evidence["scans"] >= 1.25 * old.evidence["scans"] + 1


def _with_first(deviation: Deviation, first_s: float) -> Deviation:
    return replace(deviation, first_s=min(first_s, deviation.first_s))
