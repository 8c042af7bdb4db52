"""Missions across storeys: a room route cut into legs, one per storey, and the change between two.

A leg is the part of the route on one storey: its rooms and doors (a :class:`RoomRoute` the cascade
joins as any other), ended by the goal or by a change of storeys (a :class:`StoreyChange`). The change
is a short list of :class:`Phase`\\ s the runtime steps through with the robot standing at the
connection's landing: a lift is called, waited for, entered, ridden and left; a ramp or a stair is
driven or climbed (the 2D twin cannot drive a slope between two grids: the phase lasts as long as its
length at the robot's pace on it); a hand-over waits for the operator's Continue. Then the robot is
on the next storey, at the connection's landing there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from bimnav.building import Building
from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import GridError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid
from bimnav.navigation.cascade import PlanningGrid
from bimnav.navigation.config import StoreyChangeConfig
from bimnav.navigation.robot_interface import PoseSource
from bimnav.semantic import RoomRoute, StoreyChange


@dataclass(frozen=True)
class Leg:
    """The part of a route on ``storey``: ``route`` (its rooms and doors, no change of storeys in it),
    then ``change`` to the next storey, or None where the leg ends at the goal."""

    storey: str
    route: RoomRoute
    change: StoreyChange | None = None


@dataclass(frozen=True)
class Phase:
    """One step of a change of storeys, as the operator reads it (``what``); ``duration_s`` None: it
    lasts until the operator says Continue (a hand-over)."""

    what: str
    duration_s: float | None


def legs_of(route: RoomRoute, building: Building) -> tuple[Leg, ...]:
    """``route`` cut at each change of storeys. A door passage has four waypoints after the room it
    leaves (before, at, after the door, the next room), a change three (the landing left, the landing
    reached, the room there)."""
    changes = {c.step: c for c in route.storey_changes}
    legs: list[Leg] = []
    first_room, first_point, point = 0, 0, 1
    for step in range(len(route.doors)):
        change = changes.get(step)
        if change is None:
            point += 4
            continue
        legs.append(Leg(change.from_storey, _part(route, first_room, step, first_point, point - 1), change))
        first_room, first_point = step + 1, point + 2
        point += 3
    last = len(route.rooms) - 1
    storey = building.space(route.rooms[last]).storey or ""
    legs.append(Leg(storey, _part(route, first_room, last, first_point, len(route.waypoints) - 1)))
    return tuple(legs)


def _part(route: RoomRoute, first: int, last: int, first_point: int, last_point: int) -> RoomRoute:
    return replace(route, rooms=route.rooms[first:last + 1], room_labels=route.room_labels[first:last + 1],
                   doors=route.doors[first:last], door_labels=route.door_labels[first:last],
                   waypoints=route.waypoints[first_point:last_point + 1], storey_changes=())


def phases(change: StoreyChange, building: Building, config: StoreyChangeConfig) -> tuple[Phase, ...]:
    """What the robot does to take ``change``, in order, with how long each part lasts."""
    to = change.to_storey_name or change.to_storey
    rise_m = abs(building.storey(change.to_storey).elevation_m - building.storey(change.from_storey).elevation_m)
    if change.kind == "lift":
        return (Phase(f"calling lift {change.label}", config.lift_call_s),
                Phase(f"waiting for lift {change.label}", config.lift_wait_s),
                Phase(f"entering lift {change.label}", config.lift_enter_s),
                Phase(f"riding lift {change.label} to {to}", config.lift_ride_s_per_m * rise_m),
                Phase(f"leaving lift {change.label} on {to}", config.lift_leave_s))
    if change.kind == "handover":
        return (Phase(f"waiting for the operator: carry the robot by {change.label} to the landing at "
                      f"x={change.end_xy[0]:.2f}, y={change.end_xy[1]:.2f} on {to}, then Continue", None),)
    length_m = math.hypot(math.dist(change.start_xy, change.end_xy), rise_m)
    if change.kind == "ramp":
        return (Phase(f"driving ramp {change.label} to {to}", length_m / config.ramp_speed_mps),)
    return (Phase(f"climbing stair {change.label} to {to}", length_m / config.stair_speed_mps),)


class StoreySwitch(Protocol):
    """Puts the robot on another storey: the twin builds that storey's world and sets the simulated
    robot down in it; a robot that was carried or rode a lift is simply there. Either way the pose
    source comes back new, started at the connection's known pose on that storey's grid."""

    def __call__(self, grid: OccupancyGrid, pose: Pose2D) -> PoseSource: ...


def landing_pose(grid: OccupancyGrid, xy: tuple[float, float], robot: RobotSpec, yaw_rad: float) -> Pose2D:
    """Where the robot stands at a connection's landing ``xy`` on ``grid``: the free cell nearest it
    where it can turn on the spot (else where it fits), heading ``yaw_rad``."""
    for radius in (robot.circumscribed_radius_m, robot.inscribed_radius_m):
        planning = PlanningGrid.from_grid(grid, radius_m=radius)
        try:
            cell = planning.free_cell_near(*xy, "the landing")
        except GridError:
            continue
        x, y = grid.frame.to_world(np.array([cell]))[0]
        return Pose2D(float(x), float(y), yaw_rad)
    raise GridError(f"the landing at x={xy[0]:.2f}, y={xy[1]:.2f} has no free floor the robot fits on")
