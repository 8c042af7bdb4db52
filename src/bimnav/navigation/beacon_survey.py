"""The active UWB beacon survey (beyond the paper, which needed a winding path driven by hand): once a
beacon is heard, find its rough position from the ranges so far, drive a loop around it — the geometry
a trilateration wants — and locate it. It watches the drive as an observer of the runtime
(:class:`bimnav.navigation.observers.DriveObserver`), taking each tick's pose for the ranges of that tick."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import shapely

from bimnav.building import Space
from bimnav.errors import GridError, NoPathError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan, UwbRange
from bimnav.grid import astar_on_costs
from bimnav.navigation import _kernels
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.mission import MissionRuntime, MissionState
from bimnav.uwb import Detection, locate

SurveyPhase = Literal["listening", "surveying", "done", "failed"]
AMBIGUITY_M = 0.1  # candidates whose misfit is within this of the best are as good as it …
COMPACT_M = 2.0  # … and while they spread further than this from it, the rough position is not known yet
STANDING_M = 1.0  # ranges heard from within this of one another come from one place: an arc
SEARCH_BLOCK_M = 1.0  # the coarse search's blocks of candidates, priced by one of them first
ROUGH_RANGES = 600  # the most ranges the coarse search weighs (a minute of them, heard at 10 Hz)


def rough_position(positions: np.ndarray, ranges: np.ndarray, *, anchor_z: float,
                   candidates: np.ndarray) -> tuple[np.ndarray, float]:
    """The candidate point (N×2 world points, e.g. the free cells) that best explains the ranges —
    a coarse search that needs no geometry, only to be near — and how far from it the candidates
    that explain them about as well spread (ranges heard along a straight stretch fit a whole arc).
    Each candidate is judged on the two thirds of the ranges it explains best: the others may have gone
    through walls (NLOS, too long). Of more than ``ROUGH_RANGES`` ranges (a long drive heard at 10 Hz),
    that many spread evenly over them are taken, so that a look costs the same after an hour."""
    if len(ranges) > ROUGH_RANGES:
        taken = np.linspace(0, len(ranges) - 1, ROUGH_RANGES).round().astype(int)
        positions, ranges = positions[taken], ranges[taken]
    horizontal = np.sqrt(np.clip(ranges ** 2 - (anchor_z - positions[:, 2]) ** 2, 0, None))
    # the candidates that cannot be the best nor within AMBIGUITY_M of it are not priced (inf): on a
    # whole floor, most of them, which keeps the look short in the control loop that makes it
    cost = _kernels.rough_search(np.ascontiguousarray(candidates, dtype=float),
                                 np.ascontiguousarray(positions[:, :2], dtype=float), horizontal,
                                 max(1, 2 * len(ranges) // 3), AMBIGUITY_M, SEARCH_BLOCK_M)
    best = candidates[int(np.argmin(cost))]
    rivals = candidates[cost <= cost.min() + AMBIGUITY_M]
    return best, float(np.linalg.norm(rivals - best, axis=1).max())


@dataclass
class BeaconSurvey:
    """Drives ``runtime`` round one beacon and locates it. Attached to the runtime, it takes in the pose
    of each tick; call :meth:`step` once per control tick, after the runtime's tick, with the ranges of
    that tick. It detaches itself when done or failed (:meth:`close` sooner).

    It listens while the robot goes its way until the ranges pin a rough position (not a whole arc
    of them), then drives the survey pattern round it. ``room``, when the operator knows it, keeps
    the rough position inside that room. Should the robot stop before the rough position is
    pinned, the best candidate is taken — unless all it heard came from one spot, which fits a
    whole arc: then the survey fails, saying so.

    ``bias_m`` is the tag's range bias, as ``bimnav uwb-calibrate`` gives it; None (the default): not
    known, so the survey estimates it from the pattern's own ranges, beside the beacon's position
    (:attr:`Detection.bias_m` of :attr:`result`; the rough position, which needs to be only near, goes
    without it)."""

    runtime: MissionRuntime
    beacon_id: str
    anchor_z: float
    radius_m: float = 1.0
    far_radius_m: float = 2.5
    laps: int = 3
    min_pattern_m: float = 20.0  # two windows of 70 positions 10 cm apart, with room for gaps
    bias_m: float | None = None
    room: Space | None = None
    min_samples: int = 30
    samples: list[tuple[float, float, float, float]] = field(default_factory=list)
    phase: SurveyPhase = "listening"  # listening → surveying → done | failed
    centre: np.ndarray | None = None
    result: Detection | None = None
    reason: str = ""
    _first_survey_sample: int = 0
    _next_look: int = 0
    _pose: Pose2D | None = field(default=None, repr=False)  # the estimate at the last tick
    _detach: Callable[[], None] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._next_look = self.min_samples
        self._detach = self.runtime.attach(self)

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        """The runtime's tick: the pose the ranges heard now were heard at."""
        self._pose = pose

    def settle(self, now_s: float) -> None:
        """Nothing waits: the beacon is located when the loop ends."""

    def close(self) -> None:
        """Stop watching the drive (the survey given up, or replaced by another)."""
        self._detach()

    def step(self, ranges: list[UwbRange] | None = None) -> None:
        """Take in the ranges received since the last tick (by default: read them from the robot,
        which then hands them to no one else)."""
        pose = self._pose if self._pose is not None else self.runtime.poses.pose()
        tag_z = self.runtime.site.robot.uwb_tag_height_m
        for r in self.runtime.robot.uwb_ranges() if ranges is None else ranges:
            if r.beacon_id == self.beacon_id:
                self.samples.append((pose.x_m, pose.y_m, tag_z, r.range_m))
        if self.phase == "listening" and len(self.samples) >= self._next_look:
            self._next_look = len(self.samples) + 10  # look again in a second of ranges
            self._start_pattern()
        elif self.phase == "surveying" and self.runtime.state in (MissionState.SUCCEEDED, MissionState.FAILED,
                                                                   MissionState.CANCELED):
            self._finish()
        if self.phase in ("done", "failed"):
            self.close()

    def _start_pattern(self) -> None:
        data = np.array(self.samples)
        planning = self.runtime.planning
        free = np.argwhere(~planning.blocked[::5, ::5]) * 5  # every 25 cm at 5 cm cells
        candidates = planning.frame.to_world(free)
        if self.room is not None:
            candidates = candidates[shapely.contains_xy(self.room.footprint, candidates[:, 0], candidates[:, 1])]
            if not len(candidates):
                self.phase, self.reason = "failed", f"{self.room.label} has no free floor to look in"
                return
        self.centre, spread = rough_position(data[:, :3], data[:, 3] - (self.bias_m or 0.0), anchor_z=self.anchor_z,
                                             candidates=candidates)
        if spread > COMPACT_M and self.runtime.state == MissionState.MOVING:
            return  # not known yet: listen on while the robot goes on its way
        if spread > COMPACT_M and np.ptp(data[:, :2], axis=0).max() < STANDING_M:
            self.phase = "failed"
            self.reason = (f"the robot has heard {self.beacon_id} from where it stands only, and a whole arc fits "
                           "those ranges: drive it, or name the beacon's room")
            return
        try:
            path = self._loop(self.centre)
        except (GridError, NoPathError) as exc:
            self.phase, self.reason = "failed", f"no loop can be driven round {self.beacon_id}: {exc}"
            return
        self.runtime.follow(path)
        self.phase = "surveying"
        self._first_survey_sample = len(self.samples)

    def _loop(self, centre: np.ndarray) -> MetricPath:
        """Laps through stops round the rough position, joined by A*, starting from the robot: in
        each 22.5° sector of the beacon's room that has free floor, a stop near ``radius_m`` and one
        near ``far_radius_m`` from it, taken in turn as the laps go round — a zigzag that varies the
        bearing and the range together. A beacon on equipment stands by a wall or in a corner, where
        a circle of one radius gets only an arc, and an arc of equal ranges pins its centre badly."""
        # round the boxes the lidar sees from here too, not only the BIM's walls: all of them that
        # stand where the pattern may go
        planning = self.runtime.planning_around_obstacles(self.runtime.poses.pose(),
                                                          within_m=2 * self.far_radius_m + 3.0)
        free = np.argwhere(~planning.blocked[::5, ::5]) * 5
        points = planning.frame.to_world(free)
        rooms = self.runtime.rooms  # on the planning grid's frame: the room of each free cell looked up
        room = rooms.index_at(*centre)
        if room is not None:
            points = points[rooms.of[free[:, 0], free[:, 1]] == room]
        offsets = points - centre
        distance = np.linalg.norm(offsets, axis=1)
        ring = (distance >= 0.6 * self.radius_m) & (distance <= 1.2 * self.far_radius_m)
        points, offsets, distance = points[ring], offsets[ring], distance[ring]
        if len(points) == 0:
            raise GridError("no free floor round the beacon's rough position")
        sector = np.floor((np.arctan2(offsets[:, 1], offsets[:, 0]) + math.pi) / (math.pi / 8)).astype(int) % 16
        stops: list[np.ndarray] = []
        for k in range(16):
            mine = np.nonzero(sector == k)[0]
            if len(mine):
                radius = self.radius_m if len(stops) % 2 == 0 else self.far_radius_m
                stops.append(points[mine[np.argmin(np.abs(distance[mine] - radius))]])
        # round and back: the second lap takes the sectors the other way, so no lap ends with a
        # long jump across the beacon's free floor back to where it started; and laps enough that
        # the pattern gives the windows it needs (a beacon in a corner has few sectors to go round)
        stop_cells = [planning.free_cell_near(x, y, "a survey point") for x, y in stops]
        pose = self.runtime.poses.pose()
        cells = [planning.free_cell_near(pose.x_m, pose.y_m, "the robot")]

        def go(cell) -> float:
            if cell == cells[-1]:
                return 0.0
            found = astar_on_costs(planning.costs, cells[-1], cell, min_cost=1.0).cells
            cells.extend(tuple(c) for c in found[1:])
            return float(np.linalg.norm(np.diff(found, axis=0), axis=1).sum()) * planning.frame.resolution_m

        go(stop_cells[0])  # the way in is not the pattern
        pattern_m, lap = 0.0, 0
        while lap < self.laps or (pattern_m < self.min_pattern_m and lap < 4 * self.laps):
            for cell in stop_cells if lap % 2 == 0 else stop_cells[::-1]:
                pattern_m += go(cell)
            lap += 1
        joined = np.array(cells)
        return MetricPath(joined, planning.frame.to_world(joined), 0.0, 0)

    def _finish(self) -> None:
        # only what the loop heard in the beacon's room: the ranges from before came from wherever the
        # robot happened to be, and those from the way in went through the BIM's walls (NLOS: too long)
        room = self.runtime.room_at(*self.centre) if self.centre is not None else None
        data = np.array([s for s in self.samples[self._first_survey_sample:]
                         if room is None or self.runtime.room_at(s[0], s[1]) is room]).reshape(-1, 4)
        rejected: Counter = Counter()
        found = locate(self.beacon_id, data[:, :3], data[:, 3], anchor_z=self.anchor_z, bias_m=self.bias_m,
                       min_step_m=0.1, rejected=rejected)
        if found is None:
            why = "; ".join(f"{reason} ({count})" for reason, count in rejected.most_common() if count)
            self.phase, self.reason = "failed", (f"the loop round {self.beacon_id} gave no usable window"
                                                 + (f": {why}" if why else f" ({len(data)} positions heard there)"))
            return
        self.result = found
        self.phase = "done"
        room = self.runtime.room_at(found.x_m, found.y_m)
        self.runtime.site.record_asset(self.beacon_id, found.x_m, found.y_m, found.z_m, std_x_m=found.std_x_m,
                                       std_y_m=found.std_y_m, space_id=room.id if room else None,
                                       detections=found.detections, when_s=self.runtime.now_s())
