"""The site and the runtime with storeys: a lift out of service, hand-overs allowed; a route across
storeys cut into legs; a mission in the twin that rides the lift (call, wait, enter, ride, leave), or
waits for the operator's Continue at a hand-over, and drives on on the next storey's grid."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.services.twin import digital_twin
from bimnav.errors import BimnavError, NoRouteError, UnknownDoorError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import GroundTruthPose, MissionRuntime, MissionState, PlanningGrid, Site
from bimnav.navigation.config import StoreyChangeConfig
from bimnav.navigation.route_planners import PlanRequest, SemanticCascade
from bimnav.sim import Simulator, scenario_world
from small_buildings import two_floors


def test_the_site_puts_a_lift_out_of_service_and_allows_hand_overs_telling_its_subscribers():
    site = Site(two_floors())
    changes = []
    site.subscribe(changes.append)
    assert site.planner.route("Hall", "Office").storey_changes[0].kind == "lift"
    assert site.set_out_of_service("Lift 1").id == "LF"
    with pytest.raises(NoRouteError, match="out of service on the way: Lift 1"):
        site.planner.route("Hall", "Office")
    site.set_handover_allowed(True)
    assert site.planner.route("Hall", "Office").storey_changes[0].kind == "handover"
    assert [(c.kind, c.ref) for c in changes] == [("door", "LF"), ("handover", None)]
    assert "LF" in site.store.conditions().closed_doors  # kept with the site state
    with pytest.raises(UnknownDoorError, match="no stair, ramp or lift called 'D0'"):
        site.set_out_of_service("D0")


def test_a_route_across_storeys_comes_in_legs_and_a_runtime_that_cannot_change_storeys_refuses_it():
    site = Site(two_floors())
    site.set_out_of_service("LF")
    site.set_handover_allowed(True)  # Hall → D0 → Stair 0, carried up the stair, Stair 1 → D1 → Office
    grid = site.grid("L0")
    rooms = RoomIndex(grid.frame, [s for s in site.building.spaces if s.storey == "L0"])
    planning = PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m)
    plan = SemanticCascade(site, rooms).plan(PlanRequest(Pose2D(3.0, 2.0, 0.0), "H1", (3.0, 2.0), (), 0.0, planning))
    first, second = plan.legs
    assert (first.storey, first.route.rooms, first.route.doors) == ("L0", ("H0", "S0"), ("D0",))
    assert (second.storey, second.route.rooms, second.route.doors, second.change) == ("L1", ("S1", "H1"), ("D1",), None)
    assert first.change is not None and (first.change.kind, first.change.connector) == ("handover", "ST")
    # each leg's waypoints: its first room, four per door (before, at, after, the next room)
    for leg in plan.legs:
        assert [w.kind for w in leg.route.waypoints] == ["room", "door_before", "door", "door_after", "room"]
        assert {w.ref for w in leg.route.waypoints[::4]} == set(leg.route.rooms)
    # the first leg's path ends at the stair's landing on the ground floor
    assert np.linalg.norm(plan.path.points[-1] - np.array(first.change.start_xy)) <= 0.1
    robot = Simulator(scenario_world(site.building, grid), Pose2D(3.0, 2.0, 0.0), robot=site.robot)
    runtime = MissionRuntime(site, grid, robot, GroundTruthPose(robot))  # no way to change storeys
    runtime.move("Office")
    assert runtime.state == MissionState.FAILED
    assert runtime.reason == ("the route to Office goes from Ground to Upper by an operator's hand-over Stair A, and "
                              "this robot drives one storey: send it to Stair 0 and change storeys there")


def _drive(twin, *, until=lambda runtime: False, max_s: float = 300.0) -> list[tuple[float, str, str, str]]:
    """Tick the twin until the mission ends or ``until`` holds; every tick's (time, state, reason, storey),
    and each true pose checked free on the grid of the storey it is on."""
    runtime, seen = twin.runtime, []
    while runtime.state not in (MissionState.SUCCEEDED, MissionState.FAILED) and runtime.robot.time_s < max_s:
        runtime.tick()
        seen.append((runtime.robot.time_s, runtime.state.value, runtime.reason, runtime.grid.storey))
        cell = runtime.grid.frame.to_cell(*twin.simulator.true_pose().xy)
        assert not runtime.grid.occupied[cell] and not runtime.grid.unknown[cell], (runtime.grid.storey, cell)
        if until(runtime):
            break
        runtime.robot.advance(runtime.dt_s)
    return seen


def test_a_mission_by_the_lift_calls_it_waits_enters_rides_leaves_and_drives_on_upstairs():
    site = Site(two_floors())
    twin = digital_twin(site, site.building.space("Hall"), localization="truth")
    twin.runtime.move("Office")
    seen = _drive(twin)
    assert twin.runtime.state == MissionState.SUCCEEDED, twin.runtime.reason
    phases = [(reason, storey) for _, state, reason, storey in seen if state == "CHANGING_STOREY"]
    assert list(dict.fromkeys(phases)) == [
        ("calling lift Lift 1", "L0"), ("waiting for lift Lift 1", "L0"), ("entering lift Lift 1", "L0"),
        ("riding lift Lift 1 to Upper", "L0"), ("leaving lift Lift 1 on Upper", "L0")]
    # each phase lasts as long as the policy says, in the robot's time: the ride 3 m at 1 s/m
    policy = StoreyChangeConfig()
    lasted = {}
    for t, state, reason, _ in seen:
        if state == "CHANGING_STOREY":
            lasted.setdefault(reason, [t, t])[1] = t
    expected = [policy.lift_call_s, policy.lift_wait_s, policy.lift_enter_s, 3.0 * policy.lift_ride_s_per_m,
                policy.lift_leave_s]
    assert [round(b - a + twin.runtime.dt_s, 6) for a, b in lasted.values()] == pytest.approx(expected, abs=0.051)
    # the robot left on the ground floor from the lift's landing and went on from its landing upstairs
    landings = {landing.storey: landing.point for landing in site.building.connection("LF").landings}
    storeys = [storey for *_, storey in seen]
    assert storeys == sorted(storeys) and set(storeys) == {"L0", "L1"}  # L0 first, then L1 only
    report = twin.report()
    assert (report.storeys, report.connectors) == (["L0", "L1"], ["LF"])
    assert report.rooms_visited == ["Hall", "Office"] and report.collisions == 0
    first_upstairs = twin.score.trail()  # the trail starts again where the robot was set down
    assert min(np.linalg.norm(first_upstairs - np.array(landings["L1"]), axis=1)) <= 0.3


def test_a_hand_over_waits_for_the_operator_s_continue_however_long_then_drives_on():
    site = Site(two_floors())
    site.set_out_of_service("LF")
    site.set_handover_allowed(True)
    twin = digital_twin(site, site.building.space("Hall"), localization="truth")
    runtime = twin.runtime
    with pytest.raises(BimnavError, match="no hand-over is waiting for the operator"):
        runtime.continue_handover()
    runtime.move("Office")
    _drive(twin, until=lambda r: r.awaiting_operator)
    asked = runtime.reason
    assert asked.startswith("waiting for the operator: carry the robot by Stair A to the landing at x=")
    assert asked.endswith("on Upper, then Continue")
    waited = _drive(twin, until=lambda r: r.robot.time_s > 120.0)  # minutes pass: it still waits, standing
    assert {(state, reason, storey) for _, state, reason, storey in waited} == {("CHANGING_STOREY", asked, "L0")}
    assert runtime.progress()["awaiting_operator"] is True
    runtime.continue_handover()
    _drive(twin)
    assert runtime.state == MissionState.SUCCEEDED, runtime.reason
    report = twin.report()
    assert (report.storeys, report.connectors) == (["L0", "L1"], ["handover:ST"])
    assert report.rooms_visited == ["Hall", "Stair 0", "Stair 1", "Office"]


def test_simulate_headless_has_the_simulated_operator_carry_the_robot_as_soon_as_a_hand_over_asks():
    from bimnav.app.services.simulate import SimulationRequest, simulate

    report, _ = simulate(two_floors(), SimulationRequest("Hall", "Office", localization="truth",
                                                         out_of_service=("Lift 1",), allow_handover=True))
    assert report.outcome == MissionState.SUCCEEDED, report.reason
    assert (report.storeys, report.connectors) == (["L0", "L1"], ["handover:ST"])
    with pytest.raises(NoRouteError, match="--allow-handover"):  # no way up without the hand-over: no mission
        simulate(two_floors(), SimulationRequest("Hall", "Office", localization="truth", out_of_service=("Lift 1",)))


def test_a_new_goal_while_riding_the_lift_is_refused_and_stop_cancels_the_ride_on_the_storey_it_left():
    site = Site(two_floors())
    twin = digital_twin(site, site.building.space("Hall"), localization="truth")
    runtime = twin.runtime
    runtime.move("Office")
    _drive(twin, until=lambda r: r.reason.startswith("riding lift"))
    with pytest.raises(BimnavError, match=r"the robot is changing storeys \(riding lift Lift 1 to Upper\): give it "
                                          "a new goal once it is on the next storey, or Stop"):
        runtime.plan("Hall")
    runtime.stop()
    runtime.tick()
    assert (runtime.state, runtime.reason, runtime.grid.storey) == (MissionState.CANCELED, "stopped by the operator", "L0")
    assert runtime.report().storeys == ("L0",) and runtime.awaiting_operator is False
