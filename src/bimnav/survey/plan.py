"""A whole-floor survey planned at once: the viewpoints of each room asked, the travel costs between them,
and the order that drives the least from the start dock to the end dock; or the same split across several
robots, each from its dock and back."""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError, NoPathError, UnknownRoomError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid, RoomIndex
from bimnav.survey.costs import HAZARD_COST_FACTOR, TRAVEL_CELL_M, TravelGrid, travel_costs, travel_grid, unreachable_from
from bimnav.survey.split import split_tour
from bimnav.survey.tour import solve_tour
from bimnav.survey.viewpoints import COVERAGE, RoomViewpoints, ViewpointOptions, plan_viewpoints

SNAP_RADIUS_M = 0.5  # a dock pose inside the robot's clearance of a wall moves to a free cell this near


@dataclass(frozen=True)
class SurveyOptions:
    """The survey's policy: the coverage asked of a room unless told per room, how candidates are drawn
    (:class:`ViewpointOptions`), the travel grid's cell and the hazards' cost factor
    (:func:`bimnav.survey.costs.travel_grid`), and the tour search's rounds (None: its default) and seed."""

    coverage: float = COVERAGE
    viewpoints: ViewpointOptions = ViewpointOptions()
    travel_cell_m: float = TRAVEL_CELL_M
    hazard_cost_factor: float = HAZARD_COST_FACTOR
    tour_iterations: int | None = None
    seed: int = 0


@dataclass(frozen=True)
class SurveyStop:
    """One stop of the tour: a viewpoint of room ``room_id`` (None for the docks) at ``pose``."""

    room_id: str | None
    pose: Pose2D
    cell: tuple[int, int]


@dataclass(frozen=True, eq=False)
class SurveyPlan:
    """The plan: ``stops`` in driving order, the start dock first and the end dock last; ``cost`` their
    summed travel cost (metres weighted by the cells' costs); ``rooms`` what each room asked gets (its
    viewpoints, its share seen, why not its target); ``unreachable`` the rooms the robot cannot reach from
    the start, with why."""

    stops: tuple[SurveyStop, ...]
    cost: float
    rooms: tuple[RoomViewpoints, ...]
    unreachable: Mapping[str, str]

    @property
    def short(self) -> tuple[RoomViewpoints, ...]:
        """The rooms reached whose target is not met."""
        return tuple(r for r in self.rooms if not r.met and r.room_id not in self.unreachable)


def plan_survey(grid: OccupancyGrid, rooms: RoomIndex, *, start: Pose2D | str, end: Pose2D | str | None = None,
                room_ids: Collection[str] | None = None, coverage: Mapping[str, float] | None = None,
                robot: RobotSpec = JACKAL, options: SurveyOptions = SurveyOptions(),
                door_labels: Mapping[str, str] | None = None) -> SurveyPlan:
    """Plan a survey of ``room_ids`` (ids or labels of ``rooms``; default every room) on ``grid``.

    ``start`` and ``end`` are docks: a pose, or a room (where the robot fits, the cell nearest its middle); ``end``
    defaults to ``start``. ``coverage`` maps a room's id to its target share (others get
    ``options.coverage``); ``door_labels`` names the grid's doors (by id) in the reasons. Raises
    :class:`NoPathError` when the end cannot be reached from the start and :class:`UnknownRoomError` for a
    room not on the grid.
    """
    travel = travel_grid(grid, robot, cell_m=options.travel_cell_m, hazard_cost_factor=options.hazard_cost_factor)
    start_cell = _dock(start, grid, rooms, travel.standable, "start")
    end_cell = start_cell if end is None else _dock(end, grid, rooms, travel.standable, "end")
    planned, unreachable = _viewpoints(grid, rooms, travel, {"start dock": start_cell, "end dock": end_cell},
                                       room_ids, coverage, robot, options, door_labels)
    costs, owners, cells = _nodes(travel, grid, planned, [start_cell, end_cell], unreachable)
    tour = solve_tour(costs, 0, 1, iterations=options.tour_iterations, seed=options.seed)
    return SurveyPlan(_stops(grid, owners, cells, tour.order), tour.cost, tuple(planned), unreachable)


@dataclass(frozen=True, eq=False)
class SplitSurveyPlan:
    """A survey split across robots: ``plans[k]`` robot ``k``'s (from its dock and back to it; each with
    every room asked in its ``rooms``, whoever sees it); ``makespan`` the cost of the longest."""

    plans: tuple[SurveyPlan, ...]
    makespan: float


def plan_split_survey(grid: OccupancyGrid, rooms: RoomIndex, *, docks: Sequence[Pose2D | str],
                      room_ids: Collection[str] | None = None, coverage: Mapping[str, float] | None = None,
                      robot: RobotSpec = JACKAL, options: SurveyOptions = SurveyOptions(),
                      door_labels: Mapping[str, str] | None = None,
                      fleet: Sequence[tuple[OccupancyGrid, RobotSpec]] | None = None) -> SplitSurveyPlan:
    """Plan a survey of ``room_ids`` as :func:`plan_survey` does, split across one robot per dock in
    ``docks`` (each from its dock and back to it) so that the last is back soonest
    (:func:`bimnav.survey.split.split_tour`). Raises :class:`NoPathError` when a dock cannot be reached
    from the first.

    The viewpoints are ``robot``'s on ``grid`` (give the widest robot's: every robot fits where they are).
    Without ``fleet`` every robot is ``robot``, and the split weighs its travel costs. With ``fleet``, each
    robot's own grid and profile (one per dock), it weighs time: each robot's travel costs on its own grid
    divided by its top speed (a plan's ``cost`` is then in seconds at top speed), and a viewpoint a robot
    cannot reach from its dock and back is not given to it."""
    if not docks:
        raise BimnavError("a split survey needs at least one robot's dock")
    if fleet is not None and len(fleet) != len(docks):
        raise BimnavError(f"{len(docks)} docks need as many robots' grids and profiles, got {len(fleet)}")
    travel = travel_grid(grid, robot, cell_m=options.travel_cell_m, hazard_cost_factor=options.hazard_cost_factor)
    cells = [_dock(d, grid, rooms, travel.standable, f"r{k + 1}") for k, d in enumerate(docks)]
    names = {f"r{k + 1}'s dock": cell for k, cell in enumerate(cells)}
    planned, unreachable = _viewpoints(grid, rooms, travel, names, room_ids, coverage, robot, options, door_labels)
    costs, owners, nodes = _nodes(travel, grid, planned, cells, unreachable)
    if fleet is not None:
        costs, owners, nodes = _in_time(grid, robot, travel, fleet, options, owners, nodes, unreachable)
    split = split_tour(costs, [(k, k) for k in range(len(cells))], iterations=options.tour_iterations,
                       seed=options.seed)
    plans = tuple(SurveyPlan(_stops(grid, owners, nodes, route), cost, tuple(planned), unreachable)
                  for route, cost in zip(split.routes, split.costs))
    return SplitSurveyPlan(plans, split.makespan)


def _in_time(grid: OccupancyGrid, robot: RobotSpec, travel: TravelGrid,
             fleet: Sequence[tuple[OccupancyGrid, RobotSpec]], options: SurveyOptions, owners: list[str | None],
             cells: list[tuple[int, int]], unreachable: dict[str, str]):
    """Each robot's travel times between the nodes (K × n × n: its travel costs on its own grid over its
    top speed), less the viewpoints no robot reaches from its dock and back (added to ``unreachable``)."""
    grids: dict[tuple[int, RobotSpec], TravelGrid] = {(id(grid), robot): travel}
    for own, spec in fleet:
        if own.blocked.shape != grid.blocked.shape or own.frame.resolution_m != grid.frame.resolution_m:
            raise BimnavError(f"robot {spec.name}'s grid is not of the survey's storey and resolution")
        if (id(own), spec) not in grids:
            grids[id(own), spec] = travel_grid(own, spec, cell_m=options.travel_cell_m,
                                               hazard_cost_factor=options.hazard_cost_factor)
    where = np.array(cells, np.int64)
    times = np.stack([travel_costs(grids[id(own), spec], where) / spec.max_speed_mps for own, spec in fleet])
    docks = np.arange(len(fleet))
    reached = (np.isfinite(times[docks, docks, :]) & np.isfinite(times[docks, :, docks])).any(axis=0)
    reached[docks] = True
    for k in np.flatnonzero(~reached):
        x, y = grid.frame.to_world(np.array([cells[k]]))[0]
        unreachable.setdefault(str(owners[k]), f"a viewpoint at x={x:.2f} m, y={y:.2f} m cannot be reached by any "
                                               f"robot from its dock and back")
    kept = np.flatnonzero(reached)
    return (np.ascontiguousarray(times[:, kept][:, :, kept]), [owners[k] for k in kept],
            [cells[k] for k in kept])


def _viewpoints(grid: OccupancyGrid, rooms: RoomIndex, travel: TravelGrid, docks: Mapping[str, tuple[int, int]],
                room_ids: Collection[str] | None, coverage: Mapping[str, float] | None, robot: RobotSpec,
                options: SurveyOptions, door_labels: Mapping[str, str] | None) -> tuple[list[RoomViewpoints],
                                                                                     dict[str, str]]:
    """The viewpoints of the rooms asked that the robot reaches from the first of the ``docks`` (by name), and
    why the others have none; every dock must be reachable from the first."""
    stand = travel.standable
    reach = travel.reachable(next(iter(docks.values())))
    (first, start), *others = docks.items()
    for name, cell in others:
        if not reach[cell]:
            raise NoPathError(f"the {name} at cell {cell} cannot be reached from the {first} at {start}")
    indices = _room_indices(rooms, room_ids)
    targets = [float((coverage or {}).get(rooms.spaces[i].id, options.coverage)) for i in indices]
    planned = plan_viewpoints(rooms, grid.blocked, stand & reach, robot, indices, targets, options=options.viewpoints)
    unreachable = {r.room_id: _why_unreachable(grid, rooms, i, stand, door_labels or {})
                   for i, r in zip(indices, planned) if not r.poses and (stand & (rooms.of == i)).any()}
    return planned, unreachable


def _nodes(travel: TravelGrid, grid: OccupancyGrid, planned: list[RoomViewpoints], docks: list[tuple[int, int]],
           unreachable: dict[str, str]) -> tuple[np.ndarray, list[str | None], list[tuple[int, int]]]:
    """The docks' and the viewpoints' travel costs (the docks first), their rooms (None for a dock) and
    cells, less the viewpoints that cannot be reached from the first dock and back (added to
    ``unreachable``)."""
    owners: list[str | None] = [None] * len(docks)
    cells = list(docks)
    for room in planned:
        owners += [room.room_id] * len(room.cells)
        cells += [(int(r), int(c)) for r, c in room.cells]
    costs = travel_costs(travel, np.array(cells, np.int64))
    cut = set(unreachable_from(costs, 0).tolist())
    for k in sorted(cut):  # the reachable region was searched on the same grid: none, but never silently
        x, y = grid.frame.to_world(np.array([cells[k]]))[0]
        unreachable.setdefault(str(owners[k]), f"a viewpoint at x={x:.2f} m, y={y:.2f} m cannot be reached from "
                                               f"the start and back")
    kept = [k for k in range(len(cells)) if k not in cut]
    return costs[np.ix_(kept, kept)], [owners[k] for k in kept], [cells[k] for k in kept]


def _stops(grid: OccupancyGrid, owners: list[str | None], cells: list[tuple[int, int]],
           order: Sequence[int]) -> tuple[SurveyStop, ...]:
    points = grid.frame.to_world(np.array([cells[k] for k in order]))
    return tuple(SurveyStop(owners[k], Pose2D(float(x), float(y)), cells[k]) for k, (x, y) in zip(order, points))


def _room_indices(rooms: RoomIndex, room_ids: Collection[str] | None) -> list[int]:
    if room_ids is None:
        return list(range(len(rooms.spaces)))
    by_key = {s.id: i for i, s in enumerate(rooms.spaces)} | {s.label: i for i, s in enumerate(rooms.spaces)}
    missing = [r for r in room_ids if r not in by_key]
    if missing:
        raise UnknownRoomError(f"no room {missing[0]!r} on this storey's grid")
    return list(dict.fromkeys(by_key[r] for r in room_ids))


def _dock(dock: Pose2D | str, grid: OccupancyGrid, rooms: RoomIndex, stand: np.ndarray, what: str) -> tuple[int, int]:
    """The cell of a dock: the standable cell of a room nearest its middle, or a pose's cell (or the nearest standable one)."""
    if isinstance(dock, str):
        index = _room_indices(rooms, [dock])[0]
        where = np.argwhere(stand & (rooms.of == index))
        if not len(where):
            raise NoPathError(f"the {what} dock, room {dock!r}, has no cell where the robot fits")
        centre = where[np.argmin(np.abs(where - where.mean(axis=0)).sum(axis=1))]
        return int(centre[0]), int(centre[1])
    cell = grid.frame.to_cell(dock.x_m, dock.y_m)
    grid.frame.check(cell, f"the {what} dock")
    reach = int(np.ceil(SNAP_RADIUS_M / grid.frame.resolution_m))
    r0, c0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
    window = stand[r0: cell[0] + reach + 1, c0: cell[1] + reach + 1]
    near = np.argwhere(window) + (r0, c0)
    if not len(near):
        raise BimnavError(f"the {what} dock at x={dock.x_m:.2f} m, y={dock.y_m:.2f} m has no cell where the robot "
                          f"fits within {SNAP_RADIUS_M} m")
    best = near[np.argmin(np.hypot(near[:, 0] - cell[0], near[:, 1] - cell[1]))]
    return int(best[0]), int(best[1])


def _why_unreachable(grid: OccupancyGrid, rooms: RoomIndex, index: int, stand: np.ndarray,
                     door_labels: Mapping[str, str]) -> str:
    """Why a room where the robot fits has no reachable viewpoint: the closed doors next to it, if any."""
    label = rooms.spaces[index].label
    near = ndimage.binary_dilation(rooms.of == index, iterations=max(1, round(0.3 / grid.frame.resolution_m)))
    doors = sorted(door_labels.get(d, d) for d in grid.closed_doors if near[grid.door_cells[d]].any())
    if doors:
        return f"{label}: behind closed door{'s' if len(doors) > 1 else ''} {', '.join(doors)}"
    return f"{label}: no free path from the start (the robot does not fit through the way in)"
