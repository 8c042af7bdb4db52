"""What stands of the model, element by element, as the robot's lidar sees it during a survey.

An observer of the drive (like the deviation finder, whose beam check it extends:
:class:`DeepWallCheck`): every beam of a scan, up to :attr:`ProgressConfig.within_m`, is cast on the
model's grid; where the model says it ends on an element, the real return tells whether the element is
there (a return within :attr:`DeviationConfig.tolerance_m`, 0.25 m, of its face), missing (the beam goes on
past its far face: it then goes on to judge the element behind) or hidden (something nearer). A return says
nothing of an element where the model has something opaque right behind it, within the tolerance and
:attr:`DeepWallCheck.margin_m` more: were the element not built, the beam would return from that one as near
(a short stub against the wall it abuts, whose returns are the wall's; a wall's end at a junction). It is
looked for from the element's face on, in the cells the element shares with another too (whichever the model
lists first), and a beam that went on past such a place says nothing of the element either. Glass
behind it (a mullion's panes) does not count: the lidar sees through it. Each element
is cut into 0.5 m stretches along its length; a stretch is *present* when enough beams returned from it,
*absent* when beams went through it from several poses and far outnumber its returns. An element is

- ``built`` when :attr:`ProgressConfig.min_bins` of its stretches (all, for a shorter one) are present and
  they are at least :attr:`ProgressConfig.built_share` of those judged;
- ``not_built`` when as many are absent and they are at least :attr:`ProgressConfig.absent_share` of those judged
  (a stretch of a shorter element counting as absent on more beams, from more poses; one thinner than
  :attr:`ProgressConfig.thin_m`, a mullion, is never said not built: beams go by it at the pose's error);
- ``not_observed`` otherwise: too little seen of it, or what was seen does not say (never a guess).

Judged: walls, partitions, columns, and the mullions of curtain walls, at the lidar's height. Not judged
(``not_judged``): glass (walls, curtain-wall panels, windows: the lidar sees through it) and doors (a leaf
stands open or shut, and the model has it open). States go to the site (:meth:`Site.record_element_state`),
which keeps them in the survey run's record. It watches the storeys of a model that has a schedule.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from bimnav.building import Building
from bimnav.building.model import WallKind
from bimnav.building.progress_basis import THIN_M
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, rasterize
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_shapes import axis, width
from bimnav.navigation.deviation_walls import WallCheck
from bimnav.navigation.element_state import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED
from bimnav.navigation.site import Site


@dataclass(frozen=True)
class ProgressConfig:
    """When what the lidar saw of an element says it is built, or not (the beams' tests: the deviation
    finder's :class:`DeviationConfig`, given with it)."""

    min_bins: int = 2  # stretches of 0.5 m that say so (an element of fewer: all of them)
    built_share: float = 0.5  # present among those judged: built
    absent_share: float = 0.8  # absent among those judged: not built
    short_min_beams: int = 12  # beams through a stretch of an element shorter than min_bins, to say it is absent …
    short_min_poses: int = 3  # … from this many poses
    thin_m: float = THIN_M  # an element thinner than this (a mullion) may be seen built, never said not built
    within_m: float = 10.0  # beams are judged up to this far (the deviation finder's, where it looks farther)


def judged(building: Building, storey: str | None) -> tuple[list, dict[str, str]]:
    """The storey's elements a 2-D lidar can judge, and why each of the others is not judged, by id."""
    elements: list = []
    not_judged: dict[str, str] = {}
    for wall in building.walls:
        if wall.storey != storey:
            continue
        if wall.is_glass or wall.kind == WallKind.CURTAIN_PANEL:
            not_judged[wall.id] = "glass: the lidar sees through it"
        else:
            elements.append(wall)
    elements += [c for c in building.columns if c.storey == storey]
    not_judged |= {w.id: "glass: the lidar sees through it" for w in building.windows if w.storey == storey}
    not_judged |= {d.id: "a door's leaf stands open or shut" for d in building.doors if d.storey == storey}
    return elements, not_judged


class DeepWallCheck(WallCheck):
    """The deviation finder's beam check, but a beam that went through a missing element goes on to judge
    the next one behind it (up to :attr:`depth` of them): a partition not yet built does not hide the wall
    behind it."""

    depth = 3
    margin_m = 0.05  # the element behind must be this much farther than the tolerance for a return to count

    def __init__(self, site: Site, grid: OccupancyGrid, bim: np.ndarray, config: DeviationConfig, elements: list):
        super().__init__(site, grid, bim, config, elements)
        self._compact = np.zeros(len(self.walls), bool)
        for i, element in enumerate(self.walls):
            _, u, length = axis(element.footprint)
            self._compact[i] = width(element.footprint, u) >= 0.3 * length
        self.thickness_m = np.array([min(width(e.footprint, axis(e.footprint)[1]), axis(e.footprint)[2])
                                     for e in self.walls])
        building = site.building
        glass = [w.footprint for w in building.walls if w.storey == grid.storey
                 and (w.is_glass or w.kind == WallKind.CURTAIN_PANEL)]
        glass += [w.footprint for w in building.windows if w.storey == grid.storey]
        # what the lidar sees through: were an element before it not built, the beam would go on past it
        self._see_through = rasterize(grid.frame, glass, touching=True) & (self._wall_of < 0)
        # the cells that another element shares with the one they are labelled with (at a junction, the
        # neighbour's end within this one's cells): were this one not built, a beam would return there
        claims = np.zeros(grid.frame.shape, np.int16)
        for element in self.walls:
            claims += rasterize(grid.frame, [element.footprint], touching=True) & bim
        self._shared = claims > 1

    def judge(self, pose: Pose2D, scan: LaserScan, now_s: float) -> None:
        config, frame, steps = self.config, self.grid.frame, self._steps
        angles = np.asarray(scan.angles_rad, float) + pose.yaw_rad
        ranges = np.asarray(scan.ranges_m, float)
        ranges = np.where(np.isfinite(ranges) & (ranges < scan.range_max_m), ranges, np.inf)
        xs = pose.x_m + np.cos(angles)[:, None] * steps[None, :]
        ys = pose.y_m + np.sin(angles)[:, None] * steps[None, :]
        raw_rows = np.floor((ys - frame.origin_y_m) / frame.resolution_m).astype(np.int64)
        raw_cols = np.floor((xs - frame.origin_x_m) / frame.resolution_m).astype(np.int64)
        rows, cols = np.clip(raw_rows, 0, frame.rows - 1), np.clip(raw_cols, 0, frame.cols - 1)
        outside = (rows != raw_rows) | (cols != raw_cols)  # off the grid: past the element, whatever is there
        blocked_all = self._blocked[rows, cols] | outside
        opaque_all = blocked_all & (outside | ~self._see_through[rows, cols])
        wall_at = np.where(outside, -1, self._wall_of[rows, cols])
        shared_all = self._shared[rows, cols] & ~outside
        index, beams = np.arange(len(steps))[None, :], np.arange(len(angles))
        start, alive = np.zeros(len(angles), np.int64), np.ones(len(angles), bool)
        reach = min(config.within_m, scan.range_max_m)
        for _ in range(self.depth):
            blocked = blocked_all & (index >= start[:, None])
            first = np.argmax(blocked, axis=1)
            label, expected = wall_at[beams, first], steps[first]
            leaving = (index >= first[:, None]) & (wall_at != label[:, None])
            exit_i = np.argmax(leaving, axis=1)
            judged = alive & blocked[beams, first] & (label >= 0) & leaving[beams, exit_i] & (expected >= config.near_m)
            judged &= steps[exit_i] + config.tolerance_m < reach
            square = self._compact[np.maximum(label, 0)]  # a column, a mullion: no face to graze
            judged &= square | (np.abs(np.sin(angles - self.axis_rad[np.maximum(label, 0)])) >= config.min_incidence_cos)
            # a return the model's next element behind (or its unknown) would give as well, were this one not
            # built, says nothing of it: a stub's sides against the wall it abuts, a wall's end at a junction.
            # The next one is looked for from the face on, in the cells this one shares with it (its raster is
            # wider than it: seen obliquely, a neighbour's end right behind a stub is past its raster by more
            # than the tolerance). Nor does a beam that went on past such a place: the neighbour was not there
            # either, so what it shows is the pose's error, not whether this one stands.
            behind = opaque_all & ((index >= exit_i[:, None]) | (shared_all & (index >= first[:, None])))
            next_i = np.argmax(behind, axis=1)
            alone = ~behind[beams, next_i] | (steps[next_i] - expected > config.tolerance_m + self.margin_m)
            returned = judged & alone & (np.abs(ranges - expected) <= config.tolerance_m)
            through = judged & alone & (ranges > steps[exit_i] + config.tolerance_m)
            for votes, mask in ((self.returned, returned), (self.through, through)):
                if mask.any():
                    np.add.at(votes, self._bin(label[mask], xs[mask, first[mask]], ys[mask, first[mask]]), 1)
            if not through.any():
                return
            self._keep_evidence(pose, now_s, label, through, xs[beams, first], ys[beams, first])
            alive, start = through, exit_i


class BuildProgress:
    """Takes in scans (at the robot's pose estimate); writes to ``site`` the state of each element of
    ``grid``'s storey as its evidence changes it, and every one's at :meth:`settle`."""

    def __init__(self, site: Site, grid: OccupancyGrid, *, config: DeviationConfig = DeviationConfig(),
                 progress: ProgressConfig = ProgressConfig()):
        self.site, self.grid, self.config, self.progress = site, grid, config, progress
        bim = grid.occupied & ~site.element_cells(grid)  # the model's, as designed: every door open
        for cells in grid.door_cells.values():
            bim[cells] = False
        elements, self.not_judged = judged(site.building, grid.storey)
        self.check = DeepWallCheck(site, grid, bim, replace(config, within_m=max(config.within_m, progress.within_m)),
                                   elements)
        self._scans = 0
        self._written: dict[str, str] = {}

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        if scan is None:
            return
        self.check.view_from(pose)
        self._scans += 1
        if self._scans % self.config.every == 0:
            self.check.judge(pose, scan, now_s)
        if self._scans % self.config.check_every == 0:
            self.write(now_s, changed_only=True)

    def settle(self, now_s: float) -> None:
        self.write(now_s, changed_only=False)

    def states(self) -> dict[str, dict]:
        """Each element's state and its evidence (stretches present, absent, of how many), by id."""
        c, check, p = self.config, self.check, self.progress
        absent = ((check.through >= c.min_bin_beams) & (check.through_views >= c.min_bin_poses)
                  & (check.through >= c.absent_ratio * check.returned))
        present = (check.returned >= c.min_bin_beams) & ~absent
        # a short element (a column, a mullion) is said not built on more beams, from more poses
        absent_short = absent & (check.through >= p.short_min_beams) & (check.through_views >= p.short_min_poses)
        found: dict[str, dict] = {}
        for i, element in enumerate(check.walls):
            part = slice(check._offset[i], check._offset[i + 1])
            bins = int(check._offset[i + 1] - check._offset[i])
            n_absent = int((absent if bins >= p.min_bins else absent_short)[part].sum())
            one_sided = bool(check.thickness_m[i] < p.thin_m)
            if one_sided:  # the beams that go by it at the pose's error say nothing of it
                n_absent = 0
            n_present = int(present[part].sum())
            judged_bins, enough = n_absent + n_present, min(p.min_bins, bins)
            state = NOT_OBSERVED
            if n_present >= enough and n_present >= p.built_share * judged_bins:
                state = BUILT
            elif n_absent >= enough and n_absent >= p.absent_share * judged_bins:
                state = NOT_BUILT
            found[element.id] = {"state": state, "evidence": {
                "bins_present": n_present, "bins_absent": n_absent, "bins": bins, "bin_m": c.bin_m,
                "beams_returned": int(check.returned[part].sum()), "beams_through": int(check.through[part].sum()),
                "tolerance_m": c.tolerance_m} | ({"one_sided": True} if one_sided else {})}
        for element_id, why in self.not_judged.items():
            found[element_id] = {"state": NOT_JUDGED, "evidence": {"why": why}}
        return found

    def write(self, now_s: float, *, changed_only: bool) -> None:
        """Write the elements' states to the site (``changed_only``: those whose state changed)."""
        for element_id, seen in self.states().items():
            if changed_only and self._written.get(element_id) == seen["state"]:
                continue
            if changed_only and seen["state"] == NOT_OBSERVED and element_id not in self._written:
                continue  # nothing seen of it yet: said at the end
            self._written[element_id] = seen["state"]
            self.site.record_element_state(element_id, self.grid.storey, seen["state"], seen["evidence"], now_s)


def is_watched(building: Building) -> bool:
    """Whether a survey of ``building`` judges its elements: it has a construction schedule."""
    return building.schedule is not None and bool(building.schedule.tasks)
