"""As-built deviations: what the robot saw that contradicts the model, for the model's keepers.

- **A wall not built.** Every beam of a scan is cast on the BIM's grid (as planned, doors open): where
  the model says it must end on a wall, the real return tells whether the wall is there (a return at
  its face), missing (the beam goes on past its far face) or hidden (something nearer). Grazing beams
  and glass (which the lidar sees through) are not judged. Each wall is cut into bins along its
  length; a bin is *absent* when beams went through it from several robot poses and far outnumber
  those it returned, *present* when it returned enough. A wall is not built when enough of its judged
  bins are absent (:attr:`DeviationConfig.min_absent_share`), the bins the robot had a clear view of.
- **A partition the model lacks.** Newly seen elements (:mod:`bimnav.navigation.element_finder`) lying within
  a hand's breadth of one another are one object (the lidar sees a partition's two faces as two); one
  long and thin enough is a partition, unless it runs along a BIM wall close by (that wall, where the
  pose estimate's drift put its returns).
- **A door found closed or blocked.** Newly seen elements across half a door's width or more, within its
  wall's thickness, are the door leaf (closed); elements before the door that leave the robot no way
  through it, on the grid round the door inflated by the robot's radius, block it — where the design
  let it through.

The confidence of a wall not built is the share of its judged bins found absent times the share of
its length judged; of the others, how far their elements' evidence goes past the least that makes an
element (:attr:`DeviationConfig.sure_scans`, :attr:`DeviationConfig.sure_poses`). Each deviation is
written to the site (:meth:`bimnav.navigation.site.Site.record_deviation`), which closes a blocked
door to the planner; one this finder recorded is cleared when its evidence no longer holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage
from shapely import wkt
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

from bimnav.building import Door, Wall
from bimnav.building.model import WallKind
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.grid import OccupancyGrid, door_opening, rasterize
from bimnav.navigation.deviation import (
    DOOR_BLOCKED,
    DOOR_CLOSED,
    EXTRA_PARTITION,
    WALL_NOT_BUILT,
    Deviation,
)
from bimnav.navigation.site import Site


@dataclass(frozen=True)
class DeviationConfig:
    """When the evidence is a deviation (defaults for a 10 Hz, 360-beam lidar on a 5 cm grid)."""

    within_m: float = 6.0  # beams are judged up to this far
    tolerance_m: float = 0.25  # a return this near the wall's face is the wall
    min_incidence_cos: float = 0.35  # beams more than ~70° off the wall's normal are not judged
    near_m: float = 0.3  # walls nearer the lidar than this are not judged
    bin_m: float = 0.5
    min_bin_beams: int = 4  # beams that judged a bin
    min_bin_poses: int = 2  # distinct robot poses that saw through it …
    pose_spacing_m: float = 0.4  # … at least this far apart
    absent_ratio: float = 4.0  # beams through a bin outnumber its returns this much: absent
    min_absent_bins: int = 4  # at least 2 m of wall seen through
    min_absent_share: float = 0.8
    every: int = 2  # scans between wall judgements
    check_every: int = 20  # scans between looks at all the evidence
    partition_min_length_m: float = 1.5
    partition_max_width_m: float = 0.5
    merge_gap_m: float = 0.35  # elements this near one another are one object
    double_within_m: float = 0.6  # a wall-like element mostly this near a parallel BIM wall is that wall
    door_reach_m: float = 1.5  # elements this far round a door's opening may block it
    min_leaf_share: float = 0.5  # what stands in a doorway across this share of its width: the door, closed
    sure_scans: int = 16
    sure_poses: int = 6
    max_points: int = 200  # evidence kept per deviation
    max_poses: int = 40


class DeviationFinder:
    """Takes in scans (at the robot's pose estimate); keeps ``site``'s deviations on ``grid``'s storey in
    step with what they and the site's newly seen elements show."""

    def __init__(self, site: Site, grid: OccupancyGrid, *, config: DeviationConfig = DeviationConfig()):
        self.site, self.grid, self.config = site, grid, config
        frame = grid.frame
        self._bim = grid.occupied & ~site.element_cells(grid)  # the model's, without what the robot found
        for door, cells in grid.door_cells.items():  # as designed: every door open but those closed by hand
            if door not in site.store.closed_doors() and door not in site.planner.map.impassable:
                self._bim[cells] = False
        self._blocked = self._bim | grid.unknown
        building = site.building
        windows = rasterize(frame, [w.footprint for w in building.windows if w.storey == grid.storey], touching=True)
        self.walls: list[Wall] = [w for w in building.walls if w.storey == grid.storey and w.kind == WallKind.WALL
                                  and not w.is_glass]
        self._wall_of = np.full(frame.shape, -1, np.int32)
        self._axis = np.zeros(len(self.walls))
        self._origin = np.zeros((len(self.walls), 2))
        self._offset = np.zeros(len(self.walls) + 1, np.int64)
        for i, wall in enumerate(self.walls):
            cells = rasterize(frame, [wall.footprint], touching=True) & self._bim & ~windows
            self._wall_of[cells & (self._wall_of < 0)] = i
            (x0, y0), u, length = _axis(wall.footprint)
            self._axis[i], self._origin[i] = math.atan2(u[1], u[0]), (x0, y0)
            self._offset[i + 1] = self._offset[i] + max(1, math.ceil(length / config.bin_m))
        bins = int(self._offset[-1])
        self.through = np.zeros(bins, np.int32)
        self.returned = np.zeros(bins, np.int32)
        self.through_views = np.zeros(bins, np.int32)
        self._last_view = np.full(bins, -1, np.int64)
        self._points: dict[int, list[tuple[float, float]]] = {}
        self._poses: dict[int, list[tuple[float, float, float]]] = {}
        self._scans_through: dict[int, int] = {}
        self._first_s: dict[int, float] = {}
        self._view: int = -1
        self._view_pose: Pose2D | None = None
        self._scans = 0
        self._steps = np.arange(1, int(config.within_m / (0.7 * frame.resolution_m)) + 1) * 0.7 * frame.resolution_m
        self._baseline: dict[str, bool] = {}
        self.mine: set[str] = set()  # the deviations this finder recorded

    # -- evidence -----------------------------------------------------------------------------------
    def observe(self, pose: Pose2D, scan: LaserScan, now_s: float) -> None:
        """Take in ``scan``, taken at ``pose`` at ``now_s``."""
        config = self.config
        if self._view_pose is None or math.hypot(pose.x_m - self._view_pose.x_m,
                                                 pose.y_m - self._view_pose.y_m) >= config.pose_spacing_m:
            self._view, self._view_pose = self._view + 1, pose
        self._scans += 1
        if self._scans % config.every == 0:
            self._judge_beams(pose, scan, now_s)
        if self._scans % config.check_every == 0:
            self.update(now_s)

    def _judge_beams(self, pose: Pose2D, scan: LaserScan, now_s: float) -> None:
        config, frame = self.config, self.grid.frame
        angles = np.asarray(scan.angles_rad, float) + pose.yaw_rad
        ranges = np.asarray(scan.ranges_m, float)
        ranges = np.where(np.isfinite(ranges) & (ranges < scan.range_max_m), ranges, np.inf)
        steps = self._steps
        xs = pose.x_m + np.cos(angles)[:, None] * steps[None, :]
        ys = pose.y_m + np.sin(angles)[:, None] * steps[None, :]
        rows = np.clip(np.floor((ys - frame.origin_y_m) / frame.resolution_m).astype(np.int64), 0, frame.rows - 1)
        cols = np.clip(np.floor((xs - frame.origin_x_m) / frame.resolution_m).astype(np.int64), 0, frame.cols - 1)
        blocked = self._blocked[rows, cols]
        first = np.argmax(blocked, axis=1)
        beams = np.arange(len(angles))
        label = self._wall_of[rows[beams, first], cols[beams, first]]
        expected = steps[first]
        after = np.arange(len(steps))[None, :] >= first[:, None]
        leaving = after & (self._wall_of[rows, cols] != label[:, None])
        exit_i = np.argmax(leaving, axis=1)
        judged = blocked[beams, first] & (label >= 0) & leaving[beams, exit_i] & (expected >= config.near_m)
        judged &= steps[exit_i] + config.tolerance_m < min(config.within_m, scan.range_max_m)
        axis = self._axis[np.maximum(label, 0)]
        judged &= np.abs(np.sin(angles - axis)) >= config.min_incidence_cos
        returned = judged & (np.abs(ranges - expected) <= config.tolerance_m)
        through = judged & (ranges > steps[exit_i] + config.tolerance_m)
        for votes, mask in ((self.returned, returned), (self.through, through)):
            if mask.any():
                np.add.at(votes, self._bin(label[mask], xs[mask, first[mask]], ys[mask, first[mask]]), 1)
        if not through.any():
            return
        where = self._bin(label[through], xs[through, first[through]], ys[through, first[through]])
        fresh = np.unique(where[self._last_view[where] < self._view])
        self.through_views[fresh] += 1
        self._last_view[fresh] = self._view
        for wall in np.unique(label[through]):
            mine = through & (label == wall)
            i = int(wall)
            self._scans_through[i] = self._scans_through.get(i, 0) + 1
            self._first_s.setdefault(i, now_s)
            points = self._points.setdefault(i, [])
            if len(points) < config.max_points:
                crossing = np.column_stack([xs[mine, first[mine]], ys[mine, first[mine]]])[:: 3]
                points.extend((round(float(x), 3), round(float(y), 3)) for x, y in crossing)
            poses = self._poses.setdefault(i, [])
            at = (round(pose.x_m, 3), round(pose.y_m, 3), round(pose.yaw_rad, 3))
            if len(poses) < config.max_poses and (not poses or math.dist(poses[-1][:2], at[:2]) >= config.pose_spacing_m):
                poses.append(at)

    def _bin(self, walls: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The flat bin index of points ``(x, y)`` on the walls ``walls``."""
        along = ((x - self._origin[walls, 0]) * np.cos(self._axis[walls])
                 + (y - self._origin[walls, 1]) * np.sin(self._axis[walls]))
        count = self._offset[walls + 1] - self._offset[walls]
        return self._offset[walls] + np.clip(np.floor(along / self.config.bin_m).astype(np.int64), 0, count - 1)

    # -- verdicts -----------------------------------------------------------------------------------
    def walls_not_built(self) -> list[tuple[int, float, int, int]]:
        """``(wall index, confidence, absent bins, judged bins)`` of each wall the evidence says was not
        built; and (as negative confidence) the walls it says stand, so that an earlier verdict clears."""
        c = self.config
        absent = ((self.through >= c.min_bin_beams) & (self.through_views >= c.min_bin_poses)
                  & (self.through >= c.absent_ratio * self.returned))
        present = (self.returned >= c.min_bin_beams) & ~absent
        verdicts = []
        for i in range(len(self.walls)):
            part = slice(self._offset[i], self._offset[i + 1])
            n_absent, n_judged = int(absent[part].sum()), int((absent[part] | present[part]).sum())
            bins = int(self._offset[i + 1] - self._offset[i])
            if n_absent >= c.min_absent_bins and n_absent >= c.min_absent_share * n_judged:
                verdicts.append((i, n_absent / n_judged * min(1.0, n_judged / bins), n_absent, n_judged))
            elif n_judged >= c.min_absent_bins:
                verdicts.append((i, -1.0, n_absent, n_judged))
        return verdicts

    def deviations(self, now_s: float) -> tuple[dict[str, Deviation], set[str]]:
        """The deviations the evidence shows now, and the ids of walls it shows standing."""
        found: dict[str, Deviation] = {}
        standing: set[str] = set()
        for i, confidence, n_absent, n_judged in self.walls_not_built():
            wall = self.walls[i]
            key = f"{WALL_NOT_BUILT}:{wall.id}"
            if confidence < 0:
                standing.add(key)
                continue
            found[key] = self._wall_deviation(key, i, wall, confidence, n_absent, n_judged, now_s)
        elements = [e for e in self.site.new_elements() if e["storey"] == self.grid.storey]
        leaves: set[str] = set()  # what stands across a doorway is the door, closed: no partition
        for deviation in self._doors(elements):
            found[deviation.id] = deviation
            if deviation.kind == DOOR_CLOSED:
                leaves.update(deviation.evidence["elements"])
        for group in _groups(elements, self.config.merge_gap_m):
            partition = self._partition(group) if not leaves & {e["id"] for e in group} else None
            if partition is not None:
                found[partition.id] = partition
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

    # -- each kind ----------------------------------------------------------------------------------
    def _wall_deviation(self, key: str, i: int, wall: Wall, confidence: float, n_absent: int, n_judged: int,
                        now_s: float) -> Deviation:
        part = slice(self._offset[i], self._offset[i + 1])
        centre = wall.footprint.centroid
        spaces = self._spaces_beside(wall)
        poses = [list(p) for p in self._poses.get(i, [])]
        evidence = {"points": [list(p) for p in self._points.get(i, [])], "poses": poses,
                    "scans": self._scans_through.get(i, 0), "beams_through": int(self.through[part].sum()),
                    "beams_returned": int(self.returned[part].sum()), "bins_absent": n_absent, "bins_judged": n_judged,
                    "bins": int(self._offset[i + 1] - self._offset[i]), "bin_m": self.config.bin_m}
        summary = (f"{wall.name}: the lidar saw through it in {evidence['scans']} scans from "
                   f"{len(poses)} poses ({evidence['beams_through']} beams went through it, "
                   f"{evidence['beams_returned']} returned from it); {n_absent} of the {n_judged} "
                   f"{self.config.bin_m:g} m stretches seen are missing")
        return Deviation(key, WALL_NOT_BUILT, self.grid.storey, wall.id, (wall.id, *spaces), wall.footprint.wkt,
                         centre.x, centre.y, round(confidence, 3), evidence, self._first_s.get(i, now_s), now_s, summary)

    def _partition(self, group: list[dict]) -> Deviation | None:
        c = self.config
        shape = unary_union([wkt.loads(e["footprint_wkt"]) for e in group])
        (x0, y0), u, length = _axis(shape)
        width = _width(shape, u)
        if length < c.partition_min_length_m or width > c.partition_max_width_m:
            return None
        outline = shape.minimum_rotated_rectangle
        if self._doubles_a_wall(outline, u):
            return None
        centre = outline.centroid
        spaces = tuple(s.id for s in self.site.building.spaces_on(self.grid.storey)
                       if not s.derived and s.footprint.intersects(outline))
        walls = tuple(w.id for w in self.site.building.walls if w.storey == self.grid.storey
                      and w.footprint.distance(outline) < c.merge_gap_m)
        room = self._room_label(centre)
        summary = (f"a partition {length:.2f} m long{room} stands where the model has free floor: "
                   + _element_words(group))
        ids = sorted(e["id"] for e in group)
        return Deviation(f"{EXTRA_PARTITION}:{ids[0]}", EXTRA_PARTITION, self.grid.storey, None, spaces + walls,
                         outline.wkt, centre.x, centre.y, self._sureness(group), _element_evidence(group),
                         min(e["first_s"] for e in group), max(e["last_s"] for e in group), summary)

    def _doors(self, elements: list[dict]) -> list[Deviation]:
        if not elements:
            return []
        frame = self.grid.frame
        shapes = [wkt.loads(e["footprint_wkt"]) for e in elements]
        found_cells = rasterize(frame, shapes)
        radius_cells = self.site.robot.inscribed_radius_m / frame.resolution_m
        out = []
        for door in self.site.building.doors:
            if door.id not in self.grid.door_cells or self._bim[self.grid.door_cells[door.id]].any():
                continue  # not on this storey's grid, or closed by hand or impassable as designed
            reach = door.width_m / 2 + self.config.door_reach_m
            cx, cy = door.centre
            near = [i for i, s in enumerate(shapes) if s.intersects(box(cx - reach, cy - reach, cx + reach, cy + reach))]
            if not near:
                continue
            group = [elements[i] for i in near]
            opening = door_opening(door)
            if _leaf_share(door, [shapes[i] for i in near]) >= self.config.min_leaf_share:
                kind, how = DOOR_CLOSED, "something stands across its opening (returns in the doorway)"
            else:
                if door.id not in self._baseline:
                    self._baseline[door.id] = self._passable(door, reach, None, radius_cells)
                if not self._baseline[door.id] or self._passable(door, reach, found_cells, radius_cells):
                    continue
                kind, how = DOOR_BLOCKED, "what stands before it leaves the robot no way through"
            key = f"{kind}:{door.id}"
            summary = f"{door.name or door.id}: {how}; " + _element_words(group)
            x, y = door.centre
            out.append(Deviation(key, kind, self.grid.storey, door.id, (door.id, *door.spaces),
                                 unary_union([opening, *(shapes[i] for i in near)]).wkt, x, y,
                                 self._sureness(group), _element_evidence(group),
                                 min(e["first_s"] for e in group), max(e["last_s"] for e in group), summary))
        return out

    def _passable(self, door: Door, reach: float, found: np.ndarray | None, radius_cells: float) -> bool:
        """Whether the robot can go through ``door`` on the grid round it (with ``found`` blocked too)."""
        frame = self.grid.frame
        cx, cy = door.centre
        r0, c0 = frame.to_cell(cx - reach, cy - reach)
        r1, c1 = frame.to_cell(cx + reach, cy + reach)
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1 + 1, frame.rows), min(c1 + 1, frame.cols)
        blocked = self._blocked[r0:r1, c0:c1].copy()
        if found is not None:
            blocked |= found[r0:r1, c0:c1]
        fits = ndimage.distance_transform_edt(~blocked) > radius_cells
        labels, _ = ndimage.label(fits)
        rows, cols = np.mgrid[r0:r1, c0:c1]
        side = ((frame.origin_x_m + (cols + 0.5) * frame.resolution_m - cx) * door.normal[0]
                + (frame.origin_y_m + (rows + 0.5) * frame.resolution_m - cy) * door.normal[1])
        clear_m = door.wall_thickness_m / 2 + 0.3
        door_rows, door_cols = self.grid.door_cells[door.id]
        inside = (door_rows >= r0) & (door_rows < r1) & (door_cols >= c0) & (door_cols < c1)
        through = set(np.unique(labels[door_rows[inside] - r0, door_cols[inside] - c0])) - {0}
        ahead = set(np.unique(labels[(side >= clear_m) & fits]))
        behind = set(np.unique(labels[(side <= -clear_m) & fits]))
        return bool(through & ahead & behind)

    # -- the parts ------------------------------------------------------------------------------------
    def _doubles_a_wall(self, outline, u: tuple[float, float]) -> bool:
        """Whether a wall-like element lies along a BIM wall, parallel to it and mostly within
        :attr:`DeviationConfig.double_within_m` of it: that wall, seen where the pose estimate's drift
        put it, not a partition of its own."""
        c = self.config
        for i, wall in enumerate(self.walls):
            if abs(math.sin(math.atan2(u[1], u[0]) - self._axis[i])) > math.sin(math.radians(15)):
                continue
            near = wall.footprint.buffer(c.double_within_m)
            if near.intersects(outline) and near.intersection(outline).area >= 0.5 * outline.area:
                return True
        return False

    def _sureness(self, group: list[dict]) -> float:
        c = self.config
        return round(max(min(1.0, e["scans"] / c.sure_scans) * min(1.0, e["poses"] / c.sure_poses) for e in group), 3)

    def _spaces_beside(self, wall: Wall) -> tuple[str, ...]:
        (x0, y0), u, length = _axis(wall.footprint)
        mx, my = x0 + u[0] * length / 2, y0 + u[1] * length / 2
        off = _width(wall.footprint, u) / 2 + 0.3
        ids = []
        for sign in (1, -1):
            at = Point(mx - sign * u[1] * off, my + sign * u[0] * off)
            ids += [s.id for s in self.site.building.spaces_on(self.grid.storey) if not s.derived and s.footprint.contains(at)]
        return tuple(dict.fromkeys(ids))

    def _room_label(self, at: Point) -> str:
        space = next((s for s in self.site.building.spaces_on(self.grid.storey) if s.footprint.contains(at)), None)
        return f" in {space.label}" if space is not None else ""


def _leaf_share(door: Door, shapes) -> float:
    """The share of the door's width that ``shapes`` cover within its leaf zone (a closed leaf spans it;
    returns from a jamb that the pose estimate's error puts in the doorway do not)."""
    inside = unary_union([s.intersection(_leaf_zone(door)) for s in shapes])
    if inside.is_empty:
        return 0.0
    nx, ny = door.normal
    along = np.asarray([c for part in getattr(inside, "geoms", [inside]) if hasattr(part, "exterior")
                        for c in part.exterior.coords]) @ np.array([ny, -nx])
    return float((along.max() - along.min()) / door.width_m) if len(along) else 0.0


def _leaf_zone(door: Door):
    """Where a closed leaf stands: the opening within the wall's thickness and a cell (what stands just
    before the door, with the pose estimate's error, blocks it rather than closes it)."""
    cx, cy = door.centre
    nx, ny = door.normal
    half_w, half_d = door.width_m / 2, door.wall_thickness_m / 2 + 0.05
    ax, ay = ny, -nx
    return Polygon([(cx + sa * ax * half_w + sn * nx * half_d, cy + sa * ay * half_w + sn * ny * half_d)
                    for sa, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def _axis(shape) -> tuple[tuple[float, float], tuple[float, float], float]:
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


def _width(shape, u: tuple[float, float]) -> float:
    coords = np.asarray(shape.minimum_rotated_rectangle.exterior.coords)
    across = coords @ np.array([-u[1], u[0]])
    return float(across.max() - across.min())


def _groups(elements: list[dict], gap_m: float) -> list[list[dict]]:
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
    groups: dict[int, list[dict]] = {}
    for i, element in enumerate(elements):
        groups.setdefault(root(i), []).append(element)
    return list(groups.values())


def _element_evidence(group: list[dict]) -> dict:
    points = [[round(x, 3), round(y, 3)] for e in group
              for x, y in wkt.loads(e["footprint_wkt"]).exterior.coords[:-1]]
    return {"elements": sorted(e["id"] for e in group), "points": points,
            "scans": max(e["scans"] for e in group), "robot_poses": max(e["poses"] for e in group),
            "returns": sum(e["points"] for e in group)}


def _element_words(group: list[dict]) -> str:
    return "; ".join(f"element {e['id']} returned in {e['scans']} scans from {e['poses']} robot poses "
                     f"({e['points']} returns)" for e in sorted(group, key=lambda e: e["id"]))


def _changed(old: Deviation, new: Deviation) -> bool:
    """Worth writing again: another place or kind, or the confidence or the evidence grown by much
    (not at every look: each write tells the site's subscribers)."""
    return (old.kind, old.global_ids, old.footprint_wkt) != (new.kind, new.global_ids, new.footprint_wkt) or \
        abs(old.confidence - new.confidence) >= 0.05 or new.evidence["scans"] >= 1.25 * old.evidence["scans"] + 1


def _with_first(deviation: Deviation, first_s: float) -> Deviation:
    return replace(deviation, first_s=min(first_s, deviation.first_s))

