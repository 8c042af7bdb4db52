"""The storey-change driver on a two-storey building: the legs of a route across storeys, the phases
of a change timed on the robot's clock (a lift's five, a hand-over's wait for Continue), the robot put
on the next storey at the landing, and the next leg's path from there."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Point

from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import PlanningGrid, Site
from bimnav.navigation.config import StoreyChangeConfig
from bimnav.navigation.route_planners import PlanRequest, SemanticCascade
from bimnav.navigation.storey_driver import StoreyChangeDriver
from small_buildings import two_floors


def plan_to_office(site: Site):
    grid = site.grid("L0")
    rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == "L0"])
    planning = PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m)
    return SemanticCascade(site, rooms).plan(PlanRequest(Pose2D(3.0, 2.0, 0.0), "H1", (3.0, 2.0), (), 0.0, planning))


class Switch:
    """Puts the robot down where it is asked to, remembering where."""

    def __init__(self):
        self.calls: list[tuple[str, Pose2D]] = []

    def __call__(self, grid, pose):
        self.calls.append((grid.storey, pose))
        return f"poses on {grid.storey}"


@pytest.mark.parametrize("config", [StoreyChangeConfig(), StoreyChangeConfig(lift_call_s=1.0, lift_wait_s=0.5,
                                                                            lift_ride_s_per_m=2.0)])
def test_a_lift_is_called_waited_for_entered_ridden_and_left_each_for_as_long_as_configured(config):
    site = Site(two_floors())
    plan = plan_to_office(site)
    driver = StoreyChangeDriver(site.building, config, Switch(), "L0")
    driver.drive(plan.legs)
    change = driver.change_ahead
    assert change is not None and change.kind == "lift" and driver.leg_goal_xy((9.0, 9.0)) == change.start_xy
    # by hand: call, wait, enter, ride 3 m (the storeys' elevations), leave
    durations = [config.lift_call_s, config.lift_wait_s, config.lift_enter_s, 3.0 * config.lift_ride_s_per_m,
                 config.lift_leave_s]
    assert driver.begin(change, 10.0) == "calling lift Lift 1"
    assert not driver.awaiting_operator
    t, steps = 10.0, []
    for duration in durations:
        assert driver.advance(t + duration - 1e-6) == "waiting"
        t += duration
        steps.append(driver.advance(t))
    assert steps == ["next_phase"] * 4 + ["done"]


def test_a_hand_over_waits_for_continue_then_the_robot_is_put_at_the_landing_and_drives_the_next_leg():
    site = Site(two_floors())
    site.set_out_of_service("LF")
    site.set_handover_allowed(True)
    plan = plan_to_office(site)
    switch = Switch()
    driver = StoreyChangeDriver(site.building, StoreyChangeConfig(), switch, "L0")
    driver.drive(plan.legs)
    change = driver.change_ahead
    assert change is not None and change.kind == "handover"
    assert driver.begin(change, 0.0).startswith("waiting for the operator: carry the robot by Stair A")
    assert driver.awaiting_operator
    assert [driver.advance(t) for t in (1.0, 100.0, 1000.0)] == ["waiting"] * 3  # however long it takes
    driver.continue_handover()
    assert driver.advance(1001.0) == "done"
    grid, pose, poses = driver.put_robot(site, 0.5)
    assert (grid.storey, poses, switch.calls) == ("L1", "poses on L1", [("L1", pose)])
    assert math.dist(pose.xy, change.end_xy) < 0.5 and pose.yaw_rad == 0.5
    cell = grid.frame.to_cell(*pose.xy)
    assert not grid.occupied[cell] and not grid.unknown[cell]
    assert driver.landed(12.5) is change
    assert (driver.storeys, driver.connectors, driver.leg, driver.explored_before_m2) == (
        ["L0", "L1"], ["handover:ST"], 1, 12.5)
    assert driver.change_ahead is None and driver.leg_goal_xy((3.0, 2.0)) == (3.0, 2.0)
    path = driver.leg_path(PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m), pose)
    assert math.dist(path.points[0], pose.xy) < 0.2
    office = site.building.space("H1").footprint
    assert office.buffer(0.2).contains(Point(*path.points[-1]))
    driver.new_mission("L1")
    assert (driver.storeys, driver.connectors, driver.explored_before_m2) == (["L1"], [], 12.5)


def test_a_driver_without_a_switch_refuses_a_route_across_storeys_and_takes_one_on_a_storey():
    site = Site(two_floors())
    driver = StoreyChangeDriver(site.building, StoreyChangeConfig(), None, "L0")
    refusal = driver.refusal(plan_to_office(site))
    assert refusal == ("the route to Office goes from Ground to Upper by the lift Lift 1, and this robot drives "
                       "one storey: send it to Hall and change storeys there")
    grid = site.grid("L0")
    rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == "L0"])
    planning = PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m)
    on_one = SemanticCascade(site, rooms).plan(PlanRequest(Pose2D(3.0, 2.0, 0.0), "S0", (7.5, 3.0), (), 0.0, planning))
    assert driver.refusal(on_one) is None and on_one.legs == ()
    assert np.all(np.isfinite(on_one.path.points))
