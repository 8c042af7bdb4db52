"""Route planning, the runtime's first part: from where the robot is to what the operator asked for.

A planner takes a :class:`PlanRequest` and returns a :class:`Plan`: the metric path, and the room
route it came from, if any. :class:`SemanticCascade` is the paper's system (the room route on the
hypergraph, joined by A* door to door); :class:`BasicAStar` its comparison, one A* to a point. A room route that changes
storeys comes in legs (:mod:`bimnav.navigation.storeys`): the path is the first leg's, to the
connection's landing; :func:`leg_path` joins each next one on its own storey's grid.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex, astar_on_costs
from bimnav.navigation.cascade import MetricPath, PlanningGrid, plan_basic, plan_cascade
from bimnav.navigation.site import Site
from bimnav.navigation.storeys import Leg, legs_of
from bimnav.semantic import RoomRoute


class Mode(enum.StrEnum):
    """How the operator drives: by rooms (the semantic planner) or by points (plain A*)."""

    SEMANTIC = "semantic"
    BASIC = "basic"


@dataclass(frozen=True)
class PlanRequest:
    pose: Pose2D  # where the robot is
    goal_room: str | None  # a space's GlobalId, or None for a point
    goal_xy: tuple[float, float]
    via: tuple[str, ...]  # GlobalIds of rooms to pass through, in order
    now_s: float
    planning: PlanningGrid


@dataclass(frozen=True)
class Plan:
    path: MetricPath
    route: RoomRoute | None = None
    legs: tuple[Leg, ...] = ()  # a route across storeys: one leg per storey, ``path`` the first's


class RoutePlanner(Protocol):
    def plan(self, request: PlanRequest) -> Plan:
        """Raise a :class:`bimnav.errors.BimnavError` (NoRouteError, NoPathError …) saying why not."""


class SemanticCascade:
    """The room route from the robot's room (Gallo's SBT on the site's priced hypergraph), joined by
    A* through each door, led in from where the robot stands."""

    def __init__(self, site: Site, rooms: RoomIndex):
        self.site, self.rooms = site, rooms

    def plan(self, request: PlanRequest) -> Plan:
        if request.goal_room is None:
            raise BimnavError("semantic mode plans to a room: give a room, not a point")
        pose = request.pose
        here = self.rooms.room_at(pose.x_m, pose.y_m)
        if here is None:
            raise BimnavError(f"the robot at x={pose.x_m:.2f}, y={pose.y_m:.2f} is in no room")
        route = self.site.planner.route(here.id, request.goal_room, now_s=request.now_s, via=list(request.via))
        legs = legs_of(route, self.site.building) if route.storey_changes else ()
        if not legs:
            path = plan_cascade(route, self.site.building, request.planning)
            return Plan(_from_here(request.planning, pose, path), route)
        return Plan(leg_path(legs[0], self.site.building, request.planning, pose), route, legs)


class BasicAStar:
    """One A* over the whole storey to the point (a room's interior point, if a room was given)."""

    def plan(self, request: PlanRequest) -> Plan:
        return Plan(plan_basic(request.planning, request.pose.xy, request.goal_xy))


def leg_path(leg: Leg, building: Building, planning: PlanningGrid, pose: Pose2D) -> MetricPath:
    """The path of ``leg`` on its storey's ``planning`` grid, from ``pose``: through its rooms and doors,
    then on to the landing of the connection that ends it."""
    path = _from_here(planning, pose, plan_cascade(leg.route, building, planning))
    if leg.change is None:
        return path
    landing = planning.free_cell_near(*leg.change.start_xy, f"the landing of {leg.change.label}")
    on = astar_on_costs(planning.costs, tuple(path.cells[-1]), landing, min_cost=1.0)
    cells = np.vstack([path.cells, on.cells[1:]])
    return MetricPath(cells, planning.frame.to_world(cells), path.cost + on.cost, path.searched_cells, path.widened)


def _from_here(planning: PlanningGrid, pose: Pose2D, path: MetricPath) -> MetricPath:
    """The route's path starts at the room's centre: lead the robot there from where it is."""
    start = planning.free_cell_near(pose.x_m, pose.y_m, "the robot")
    lead = astar_on_costs(planning.costs, start, tuple(path.cells[0]), min_cost=1.0)
    cells = np.vstack([lead.cells[:-1], path.cells])
    return MetricPath(cells, planning.frame.to_world(cells), lead.cost + path.cost, path.searched_cells, path.widened)


def planners_for(site: Site, rooms: RoomIndex) -> dict[Mode, RoutePlanner]:
    """The built-in planner of each mode."""
    return {Mode.SEMANTIC: SemanticCascade(site, rooms), Mode.BASIC: BasicAStar()}


def as_mode(mode: str | Mode) -> Mode:
    try:
        return Mode(mode)
    except ValueError:
        raise BimnavError(f"mode must be one of {', '.join(m.value for m in Mode)}, got {mode!r}") from None

