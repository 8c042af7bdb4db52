"""A robot that finds the lift's car taken and whose profile climbs stairs: wait for the car, or go by
the stairs, whichever would take less time (:func:`stairs_instead`).

The times are estimates: a route's way on each storey at the speed the controller drives at most, each
change of storeys as long as its phases last, and a wait for each ride before the robot's own (the
holder's and those in line, as long as a whole ride each). A way by the stairs that passes the lift's
landing waits as long (the landing is held through the ride). The stairs are taken only where they
would save a fifth of the time, at least: the estimates are rough.
"""

from __future__ import annotations

import math

import numpy as np

from bimnav.errors import BimnavError
from bimnav.navigation.mission import MissionRuntime
from bimnav.navigation.route_planners import Mode
from bimnav.navigation.storeys import phases
from bimnav.semantic import RoomRoute

SAVES = 0.8  # the stairs are taken only where they would take at most this share of the lift's time

def route_time_s(route: RoomRoute, runtime: MissionRuntime) -> float:
    """How long ``route`` takes the robot: its way on each storey at the controller's top speed, and each
    change of storeys as long as its phases last (a lift: called, waited for, entered, ridden, left)."""
    points = route.waypoints
    travel_m = sum(math.dist((a.x, a.y), (b.x, b.y)) for a, b in zip(points, points[1:])
                   if not (a.kind == "connector_start" and b.kind == "connector_end"))
    changes = sum(p.duration_s or 0.0 for c in route.storey_changes
                  for p in phases(c, runtime.building, runtime.config.storey_change))
    return travel_m / runtime.controller_config.max_speed_mps + changes


def passes(route: RoomRoute, xy: tuple[float, float], within_m: float) -> bool:
    """Whether ``route``'s way on its first storey comes within ``within_m`` of ``xy``."""
    first = route.storey_changes[0].step if route.storey_changes else len(route.doors)
    points = np.array([(w.x, w.y) for w in route.waypoints[:1 + 4 * first + 1]], float).reshape(-1, 2)
    if len(points) < 2:
        return bool(len(points)) and math.dist(tuple(points[0]), xy) <= within_m
    a, b = points[:-1], points[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", np.asarray(xy) - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
    return bool(np.min(np.hypot(*(a + t[:, None] * ab - np.asarray(xy)).T)) <= within_m)


def stairs_instead(runtime: MissionRuntime, ahead: int, landing_m: float = 1.0) -> bool:
    """``runtime``'s robot is about to wait for the car of the lift its leg ends at, with ``ahead``
    robots before it (the one holding the car and those in line): where its profile climbs stairs and
    the way to its goal without that lift takes less time than the rides it waits for and its own, it
    is sent that way (True). Otherwise it waits (False). ``landing_m``: how far the lift's landing,
    held through a ride, reaches."""
    change = runtime.storey_change.change_ahead
    asked = runtime.asked
    site = runtime.site
    if change is None or change.kind != "lift" or "stair" not in site.robot.climbs or asked is None \
            or not isinstance(asked[0], str):
        return False
    pose = runtime.poses.pose()
    here = runtime.room_at(pose.x_m, pose.y_m)
    planner = site.planner
    if here is None or change.connector in planner.conditions.closed_doors:
        return False
    try:
        by_lift = planner.route(here.id, asked[0], now_s=runtime.now_s())
        planner.set_door_closed(change.connector)  # for this robot's plan only, given back below
        try:
            by_stairs = planner.route(here.id, asked[0], now_s=runtime.now_s())
        finally:
            planner.set_door_closed(change.connector, False)
    except BimnavError:  # no way without the lift
        return False
    ride_s = sum(p.duration_s or 0.0 for p in phases(change, runtime.building, runtime.config.storey_change))
    waits_s = ahead * ride_s
    stairs_s = route_time_s(by_stairs, runtime) + (waits_s if passes(by_stairs, change.start_xy, landing_m) else 0.0)
    if stairs_s > SAVES * (route_time_s(by_lift, runtime) + waits_s):
        return False
    planner.set_door_closed(change.connector)
    try:
        runtime.move(asked[0], mode=Mode.SEMANTIC)
    finally:
        planner.set_door_closed(change.connector, False)
    how = "the stairs" if any(c.kind == "stair" for c in by_stairs.storey_changes) else "another way"
    runtime.explain(f"lift {change.label} taken: going by {how}")
    return True
