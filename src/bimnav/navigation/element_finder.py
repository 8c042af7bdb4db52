"""Newly seen elements: what the lidar keeps returning from where the BIM has free floor — a pallet, a
partition not drawn — as opposed to a person walking by, which the next scans see through.

Each cell of the storey's grid that the BIM leaves free (and not hugging a BIM wall, whose returns are
the wall) carries a log-odds of being occupied, raised by a return in it and lowered by a beam that
passes through it (the inverse sensor model of an occupancy grid, Thrun, Burgard & Fox, *Probabilistic
Robotics*, §9.2), and the number of distinct robot poses that saw it. Cells that are likely occupied,
returned in enough scans and seen from enough poses join up into elements (but for a thin strip along a
BIM wall close by: that wall, seen where the pose estimate's drift put it); an element is cleared once
the robot has seen most of its cells empty again and none of them returning (a corner against a wall
that no beam crosses from where the robot drove does not keep pallets taken away on the map). Each new
or cleared element is written to the site (:meth:`bimnav.navigation.site.Site.record_new_element`),
which blocks it on the grids the planner and the controller use. The elements the site already holds on
the storey (found on an earlier run) are the finder's from the start, as though just seen: seen again
they grow, their place seen empty clears them (the pallets taken away since), and each new element gets
an id no element of the site had before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from shapely import wkt
from shapely.geometry import MultiPoint, Point
from shapely.geometry.base import BaseGeometry

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import GridFrame, OccupancyGrid, rasterize
from bimnav.grid.coverage import mark_seen
from bimnav.navigation.deviation_shapes import axis, doubles_a_wall, wall_axes, width
from bimnav.navigation.site import Site
from bimnav.survey.viewpoints import SURVEY_RANGE_M


@dataclass(frozen=True)
class ElementFinderConfig:
    """When returns become an element (defaults for a 10 Hz, 360-beam lidar on a 5 cm grid)."""

    within_m: float = SURVEY_RANGE_M  # returns farther than this are too sparse to judge
    empty_within_m: float = 12.0  # a beam sees the cells it crosses empty up to this far (to its return)
    wall_clearance_m: float = 0.15  # returns this near a BIM wall or door are the wall
    hit_log_odds: float = 0.85
    miss_log_odds: float = -0.4
    clamp_log_odds: float = 6.0
    occupied_log_odds: float = 2.0  # ~0.88: likely occupied
    empty_log_odds: float = 0.0  # below this a cell is seen empty; an element none of whose cells is above it …
    cleared_share: float = 0.75  # … and this share of whose cells are below it, is cleared
    min_scans: int = 8  # scans that returned from a cell
    min_poses: int = 3  # distinct robot poses that returned from it …
    pose_spacing_m: float = 0.4  # … at least this far apart
    min_area_m2: float = 0.02
    double_max_width_m: float = 0.15  # a strip this thin, along a BIM wall and …
    double_within_m: float = 0.4  # … this near it, is that wall where the pose estimate's drift put it
    check_every: int = 5  # scans between looks at the evidence


@dataclass
class NewElement:
    """One element the BIM lacks, as the evidence stands: its cells, footprint (world metres), the
    scans and poses that returned from it and when."""

    id: str
    cells: np.ndarray = field(repr=False)  # bool mask over the grid
    footprint: BaseGeometry
    scans: int
    poses: int
    points: int
    first_s: float
    last_s: float


class ElementFinder:
    """Takes in scans; keeps ``site``'s new elements on ``grid``'s storey in step with what they show."""

    def __init__(self, site: Site, grid: OccupancyGrid, *, config: ElementFinderConfig = ElementFinderConfig()):
        self.site, self.grid, self.config = site, grid, config
        frame = grid.frame
        clearance = max(1, int(math.ceil(config.wall_clearance_m / frame.resolution_m)))
        self._bim = grid.occupied & ~site.element_cells(grid)  # the model's, without what was found before
        self._candidate = ~ndimage.binary_dilation(self._bim | grid.unknown, iterations=clearance)
        self.log_odds = np.zeros(frame.shape, np.float32)
        self.hits = np.zeros(frame.shape, np.int32)
        self.views = np.zeros(frame.shape, np.int32)
        self._last_view = np.full(frame.shape, -1, np.int32)
        self._view = -1
        self._view_pose: Pose2D | None = None
        self._first_s = np.full(frame.shape, np.inf)
        self._scans = 0
        self.elements: dict[str, NewElement] = {}
        self._confirmed: np.ndarray | None = None  # the confirmed cells at the last look at the evidence
        self._element_cells: np.ndarray | None = None  # the elements' cells, all in one (None: to be made again)
        self._walls = wall_axes([w for w in site.building.walls if w.storey == grid.storey])
        self._adopt()

    def _adopt(self) -> None:
        """Take on the site's elements of this storey, on the cells where scans can judge them (one with
        none stays the site's, as it was)."""
        for known in self.site.new_elements():
            if known["storey"] != self.grid.storey:
                continue
            footprint = wkt.loads(known["footprint_wkt"])
            cells = rasterize(self.grid.frame, [footprint]) & self._candidate
            if cells.any():
                self.elements[known["id"]] = NewElement(known["id"], cells, footprint, known["scans"], known["poses"],
                                                        known["points"], known["first_s"], known["last_s"])

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        """Take in ``scan``, taken at ``pose`` (the robot's estimate) at ``now_s`` (None: no new sweep)."""
        if scan is None:
            return
        config, frame = self.config, self.grid.frame
        if self._view_pose is None or math.hypot(pose.x_m - self._view_pose.x_m,
                                                 pose.y_m - self._view_pose.y_m) >= config.pose_spacing_m:
            self._view, self._view_pose = self._view + 1, pose
        ranges = np.asarray(scan.ranges_m, float)
        angles = np.asarray(scan.angles_rad, float) + pose.yaw_rad
        # the beams reach at most within_m: only the window of the grid around the robot takes evidence
        box, window = self._window(pose, config.within_m)
        candidate = np.ascontiguousarray(self._candidate[box])
        reach = np.where(np.isfinite(ranges), np.minimum(ranges, config.within_m), config.within_m)
        through = np.zeros(window.shape, bool)
        crossed = mark_seen(through, candidate, window, pose.x_m, pose.y_m, angles,
                            np.maximum(reach - 2 * frame.resolution_m, 0.0), config.within_m)
        self._see_elements_empty(pose, angles, ranges)
        ok = np.isfinite(ranges) & (ranges < config.within_m) & (ranges < scan.range_max_m)
        points = np.column_stack([pose.x_m + ranges[ok] * np.cos(angles[ok]), pose.y_m + ranges[ok] * np.sin(angles[ok])])
        cells = window.to_cells(points) if len(points) else np.zeros((0, 2), int)
        cells = cells[window.inside(cells)]
        cells = cells[candidate[cells[:, 0], cells[:, 1]]]
        through[cells[:, 0], cells[:, 1]] = False
        # the evidence of the cells the scan saw, by their flat index in the grid (not the whole window)
        rows, cols = np.divmod(crossed[through.reshape(-1)[crossed]], window.cols)
        seen = (rows + box[0].start) * frame.cols + cols + box[1].start
        hit = np.unique((cells[:, 0] + box[0].start) * frame.cols + cells[:, 1] + box[1].start)
        log_odds, clamp = self.log_odds.reshape(-1), config.clamp_log_odds
        log_odds[seen] = np.clip(log_odds[seen] + config.miss_log_odds, -clamp, clamp)
        log_odds[hit] = np.clip(log_odds[hit] + config.hit_log_odds, -clamp, clamp)
        self.hits.reshape(-1)[hit] += 1
        last_view = self._last_view.reshape(-1)
        new_view = hit[last_view[hit] < self._view]
        self.views.reshape(-1)[new_view] += 1
        last_view[new_view] = self._view
        first_s = self._first_s.reshape(-1)
        first_s[hit] = np.minimum(first_s[hit], now_s)
        self._scans += 1
        if self._scans % config.check_every == 0:
            self.update(now_s)

    def _window(self, pose: Pose2D, radius_m: float) -> tuple[tuple[slice, slice], GridFrame]:
        """The square of the grid within ``radius_m`` of ``pose``: its slices and its frame."""
        frame = self.grid.frame
        r0, c0 = frame.to_cell(pose.x_m - radius_m, pose.y_m - radius_m)
        r1, c1 = frame.to_cell(pose.x_m + radius_m, pose.y_m + radius_m)
        box = (slice(max(r0, 0), min(r1 + 2, frame.rows)), slice(max(c0, 0), min(c1 + 2, frame.cols)))
        return box, GridFrame(frame.origin_x_m + box[1].start * frame.resolution_m,
                              frame.origin_y_m + box[0].start * frame.resolution_m, frame.resolution_m,
                              box[0].stop - box[0].start, box[1].stop - box[1].start)

    def _see_elements_empty(self, pose: Pose2D, angles: np.ndarray, ranges: np.ndarray) -> None:
        """Beyond ``within_m`` and up to ``empty_within_m``, the beams see the elements' cells they cross
        empty (an element taken away, seen from across the room; one still there stops them at its face)."""
        config, frame = self.config, self.grid.frame
        far = config.empty_within_m
        if far <= config.within_m or not any(
                e.footprint.distance(Point(pose.x_m, pose.y_m)) < far for e in self.elements.values()):
            return
        box, window = self._window(pose, far)
        if self._element_cells is None:
            self._element_cells = np.logical_or.reduce([e.cells for e in self.elements.values()])
        mask = np.ascontiguousarray(self._element_cells[box])
        reach = np.where(np.isfinite(ranges), np.minimum(ranges, far), far)
        through = np.zeros(window.shape, bool)
        rows, cols = np.divmod(mark_seen(through, mask, window, pose.x_m, pose.y_m, angles,
                                         np.maximum(reach - 2 * frame.resolution_m, 0.0), far), window.cols)
        x = window.origin_x_m + (cols + 0.5) * frame.resolution_m
        y = window.origin_y_m + (rows + 0.5) * frame.resolution_m
        beyond = np.hypot(x - pose.x_m, y - pose.y_m) > config.within_m  # nearer, the window above judged them
        rows, cols = rows[beyond] + box[0].start, cols[beyond] + box[1].start
        self.log_odds[rows, cols] = np.maximum(self.log_odds[rows, cols] + config.miss_log_odds, -config.clamp_log_odds)

    def unseen(self, box: tuple[slice, slice]) -> np.ndarray:
        """The cells of ``box`` (slices of the grid) where the finder judges (free in the BIM, off its walls)
        that no beam has yet seen empty: the far side of what stands there, for one."""
        return self._candidate[box] & (self.log_odds[box] >= self.config.empty_log_odds)

    def confirmed(self) -> np.ndarray:
        """The cells the evidence says are occupied: likely, from enough scans and enough poses."""
        c = self.config
        return (self.log_odds >= c.occupied_log_odds) & (self.hits >= c.min_scans) & (self.views >= c.min_poses)

    def settle(self, now_s: float) -> None:
        self.update(now_s)

    def update(self, now_s: float) -> None:
        """Clear the elements seen empty, grow the ones seen again, and record the new ones."""
        config, frame = self.config, self.grid.frame
        cleared = False
        for element in list(self.elements.values()):
            evidence = self.log_odds[element.cells]
            if not np.any(evidence > config.empty_log_odds) and \
                    np.count_nonzero(evidence < config.empty_log_odds) >= config.cleared_share * len(evidence):
                self._element_cells = None
                del self.elements[element.id]
                self.site.clear_new_element(element.id)
                cleared = True
        confirmed = self.confirmed()
        # the same evidence as at the last look, and no element gone since: the same components, hence
        # the same elements and nothing to record (most looks, on a drive past what the model has)
        if not cleared and self._confirmed is not None and np.array_equal(confirmed, self._confirmed):
            return
        self._confirmed = confirmed
        labels, count = ndimage.label(ndimage.binary_dilation(confirmed), structure=np.ones((3, 3), bool))
        sizes = np.bincount(labels[confirmed], minlength=count + 1)
        min_cells = max(1, int(round(config.min_area_m2 / frame.resolution_m ** 2)))
        # each component of the dilated evidence is exactly its confirmed cells grown by one cell, so an
        # element touches a component where its cells lie in it
        touches = {e.id: set(np.unique(labels[e.cells]).tolist()) for e in self.elements.values()}
        for label, box in enumerate(ndimage.find_objects(labels), start=1):
            if box is None or sizes[label] < min_cells:
                continue
            cells = np.zeros(frame.shape, bool)
            cells[box] = (labels[box] == label) & confirmed[box]
            touching = [e for e in self.elements.values() if label in touches[e.id]]
            if touching:
                cells = cells | np.logical_or.reduce([e.cells for e in touching])
                for other in touching[1:]:
                    del self.elements[other.id]
                    self.site.clear_new_element(other.id)
                element_id = touching[0].id
                touches[element_id] = set().union(*(touches[e.id] for e in touching))
            elif self._doubles_a_wall(cells):
                continue
            else:
                element_id = self.site.new_element_id()
                touches[element_id] = {label}
            element = self._element(element_id, cells, now_s)
            self._element_cells = None
            previous = self.elements.get(element_id)
            if previous is not None:  # the first sighting stays the first (an earlier run's, for one adopted)
                element.first_s = min(element.first_s, previous.first_s)
            self.elements[element_id] = element
            if previous is None or previous.cells.sum() != cells.sum():  # new, or grown: the site's block follows
                self._record(element)

    def _doubles_a_wall(self, cells: np.ndarray) -> bool:
        """Whether ``cells`` are a thin strip along a BIM wall, close by: the wall, seen off its place."""
        c = self.config
        shape = self._footprint(cells)
        _, u, _ = axis(shape)
        return width(shape, u) <= c.double_max_width_m + self.grid.frame.resolution_m and \
            doubles_a_wall(shape, u, self._walls, c.double_within_m)

    def _footprint(self, cells: np.ndarray):
        frame = self.grid.frame
        rows, cols = np.nonzero(cells)
        centres = np.column_stack([frame.origin_x_m + (cols + 0.5) * frame.resolution_m,
                                   frame.origin_y_m + (rows + 0.5) * frame.resolution_m])
        return MultiPoint(centres).convex_hull.buffer(frame.resolution_m / 2, join_style="mitre")

    def _element(self, element_id: str, cells: np.ndarray, now_s: float) -> NewElement:
        return NewElement(element_id, cells, self._footprint(cells), scans=int(self.hits[cells].max()),
                          poses=int(self.views[cells].max()), points=int(self.hits[cells].sum()),
                          first_s=float(self._first_s[cells].min()), last_s=now_s)

    def _record(self, element: NewElement) -> None:
        self.site.record_new_element(element.id, element.footprint, storey=self.grid.storey, scans=element.scans,
                                     poses=element.poses, points=element.points, first_s=element.first_s,
                                     last_s=element.last_s)
