"""Where to stop in a room so that the lidar sees a share of its floor: a greedy set cover of the room's
free cells by what the beams cross from candidate poses (Chvátal 1979), the fewest poses it can keep.

What a pose sees is what its 2-D lidar's beams cross (the robot spec's beam count, spread over a full
turn, out to :data:`SURVEY_RANGE_M` or the lidar's range if shorter), each beam stopping at the first
occupied cell: the cells the runtime's coverage marks from a scan taken there
(:class:`bimnav.navigation.coverage.Coverage`), give or take the cells a beam only clips at a corner.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.survey import _kernels

COVERAGE = 0.9  # the share of a room's free floor to see, unless asked otherwise
CANDIDATE_SPACING_M = 0.6  # candidate poses on a lattice this fine …
MAX_CANDIDATES = 64  # … made coarser in a room where it would give more candidates than this
# the floor counts as seen where the beams cross it this near the lidar: farther, a 360-beam lidar's returns
# (1° apart, 10 cm at 6 m) are too sparse to judge what stands there (the element finder's range), so a
# survey that saw a room only from farther would not know what changed in it
SURVEY_RANGE_M = 6.0


@dataclass(frozen=True)
class ViewpointOptions:
    """How candidate poses are drawn: a lattice over the cells of the room where the robot may stand,
    ``spacing_m`` apart (coarser where it would give over ``max_candidates``), at an offset drawn from
    ``seed``; each sees the floor its beams cross within ``range_m``. The cell nearest the middle of where
    the robot may stand is tried first, alone: where it sees the target share, it is the room's one
    viewpoint."""

    spacing_m: float = CANDIDATE_SPACING_M
    max_candidates: int = MAX_CANDIDATES
    seed: int = 0
    range_m: float = SURVEY_RANGE_M

    def __post_init__(self) -> None:
        if not self.range_m > 0:
            raise BimnavError(f"the range within which the floor counts as seen must be positive, got {self.range_m!r} m")
        if not self.spacing_m > 0 or self.max_candidates < 1:
            raise BimnavError(f"candidate spacing must be positive and at least one candidate allowed, got "
                              f"{self.spacing_m!r} m and {self.max_candidates!r}")


@dataclass(frozen=True, eq=False)
class RoomViewpoints:
    """The poses chosen in one room and what they see.

    ``cells`` (K×2 ``(row, col)``) and ``poses`` are the viewpoints, in the order the greedy cover took
    them; ``share`` is the share of the room's ``free_cells`` their beams cross together;
    ``reachable_share`` what every candidate sees together (the most this plan could reach); ``reason``
    says why ``target`` is not met (None when it is)."""

    room_id: str
    label: str
    target: float
    cells: np.ndarray
    poses: tuple[Pose2D, ...]
    share: float
    reachable_share: float
    free_cells: int
    reason: str | None = None
    seen: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64), repr=False)

    @property
    def met(self) -> bool:
        return self.reason is None


def plan_viewpoints(rooms: RoomIndex, blocked: np.ndarray, stand: np.ndarray, robot: RobotSpec,
                    indices: Sequence[int], targets: Sequence[float], *,
                    options: ViewpointOptions = ViewpointOptions()) -> list[RoomViewpoints]:
    """Viewpoints for each room ``rooms.spaces[i]`` of ``indices``, to see its share ``targets[k]``.

    ``blocked`` are the cells a beam stops at (occupied, or outside the building); ``stand`` the cells
    where the robot's centre may be and that it can reach. A room's free floor is its cells not
    ``blocked``. Each room's answer says whether its target is met and, if not, the share it can reach.
    """
    if blocked.shape != rooms.frame.shape or stand.shape != rooms.frame.shape:
        raise BimnavError(f"blocked {blocked.shape} and stand {stand.shape} must be the rooms' grid "
                          f"{rooms.frame.shape}")
    if len(indices) != len(targets):
        raise BimnavError(f"{len(indices)} rooms but {len(targets)} targets")
    for target in targets:
        if not 0.0 < target <= 1.0:
            raise BimnavError(f"a coverage target is a share in (0, 1], got {target!r}")
    blocked = np.ascontiguousarray(blocked, dtype=bool)
    boxes = ndimage.find_objects(rooms.of + 1, max_label=len(rooms.spaces))
    angles = np.linspace(0.0, 2.0 * math.pi, robot.lidar_beams, endpoint=False)
    max_cells = min(robot.lidar_range_m[1], options.range_m) / rooms.frame.resolution_m
    rng = np.random.default_rng(options.seed)
    return [_room(rooms, index, boxes[index], blocked, stand, angles, max_cells, target, options, rng)
            for index, target in zip(indices, targets)]


def _room(rooms: RoomIndex, index: int, box: tuple[slice, slice] | None, blocked: np.ndarray, stand: np.ndarray,
          angles: np.ndarray, max_cells: float, target: float, options: ViewpointOptions,
          rng: np.random.Generator) -> RoomViewpoints:
    space = rooms.spaces[index]
    empty = np.zeros((0, 2), np.int64)
    if box is None:
        return RoomViewpoints(space.id, space.label, target, empty, (), 0.0, 0.0, 0,
                              f"{space.label}: no cell of the grid lies in it")
    inside = rooms.of[box] == index
    free = inside & ~blocked[box]
    local = np.full(free.shape, -1, np.int32)
    n_free = int(free.sum())
    local[free] = np.arange(n_free, dtype=np.int32)
    where = stand[box] & inside
    if n_free == 0 or not where.any():
        why = "it has no free floor on the grid" if n_free == 0 else "the robot fits nowhere in it that it can reach"
        return RoomViewpoints(space.id, space.label, target, empty, (), 0.0, 0.0, n_free, f"{space.label}: {why}")
    row0, col0 = box[0].start, box[1].start
    need = math.ceil(target * n_free - 1e-9)
    centre, lattice = _candidates(where, rooms.frame.resolution_m, options, rng)
    candidates = centre
    seen = _seen(blocked, local, row0, col0, centre, angles, max_cells)
    if seen.sum() < need:  # one pose in the middle is not enough: the lattice's too
        candidates = np.concatenate((centre, lattice))
        seen = np.concatenate((seen, _seen(blocked, local, row0, col0, lattice, angles, max_cells)))
    chosen, covered = greedy_cover(seen, need)
    cells = candidates[chosen] + (row0, col0)
    share, reachable = covered / n_free, float(seen.any(axis=0).sum()) / n_free
    reason = None
    if covered < need:
        reason = (f"{space.label}: the lidar sees at most {reachable:.1%} of its free floor from where the robot "
                  f"fits, under the {target:.0%} asked")
    free_cells = np.argwhere(free) + (row0, col0)
    points = rooms.frame.to_world(cells)
    return RoomViewpoints(space.id, space.label, target, cells, tuple(Pose2D(float(x), float(y)) for x, y in points),
                          share, reachable, n_free, reason, free_cells[seen[chosen].any(axis=0)])


def _seen(blocked: np.ndarray, local: np.ndarray, row0: int, col0: int, candidates: np.ndarray, angles: np.ndarray,
          max_cells: float) -> np.ndarray:
    return _kernels.beams_visibility(blocked, local, row0, col0, candidates[:, 0] + row0, candidates[:, 1] + col0,
                                     angles, max_cells)


def _candidates(where: np.ndarray, resolution_m: float, options: ViewpointOptions,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The central candidate (1×2: the cell of ``where`` nearest its centroid) and the lattice's (K×2),
    cells of ``where``'s box."""
    cells = np.argwhere(where)
    centre = cells[np.argmin(np.abs(cells - cells.mean(axis=0)).sum(axis=1))][None, :]
    step = max(1, round(options.spacing_m / resolution_m))
    if len(cells) > options.max_candidates * step * step:  # the lattice would give too many: coarser
        step = math.ceil(math.sqrt(len(cells) / options.max_candidates))
    offset = rng.integers(0, step, 2)
    lattice = cells[((cells[:, 0] + offset[0]) % step == 0) & ((cells[:, 1] + offset[1]) % step == 0)]
    return centre.astype(np.int64), lattice[:options.max_candidates].astype(np.int64)


def greedy_cover(seen: np.ndarray, need: int) -> tuple[list[int], int]:
    """Rows of ``seen`` (K candidates × N cells) that together cover ``need`` cells, few of them: the
    row that covers most cells not yet covered first, until ``need`` are (or no row adds any); then each
    row whose cells the others cover to ``need`` without it is dropped. Returns the rows and how many
    cells they cover.

    >>> seen = np.array([[1, 1, 0, 0], [0, 1, 1, 1], [1, 0, 0, 0]], bool)
    >>> greedy_cover(seen, 4)
    ([1, 0], 4)
    """
    if len(seen) == 1:  # one candidate: the cover is it, or nothing
        count = int(seen[0].sum())
        return ([0], count) if count else ([], 0)
    gains = seen.sum(axis=1).astype(np.int64)
    covered = np.zeros(seen.shape[1], bool)
    chosen: list[int] = []
    count = 0
    while count < need:
        best = int(np.argmax(gains))
        if gains[best] <= 0:
            break
        new = seen[best] & ~covered
        covered |= new
        count += int(gains[best])
        chosen.append(best)
        gains -= seen[:, new].sum(axis=1)
    times = seen[chosen].sum(axis=0)
    for row in reversed(list(chosen)):  # the last taken add least: try dropping them first
        alone = int((seen[row] & (times == 1)).sum())
        if count - alone >= need and len(chosen) > 1:
            chosen.remove(row)
            times -= seen[row]
            count -= alone
    return chosen, count
