"""The operator session's parts, in process: the session, its study mode, its beacon panel, its views."""

from __future__ import annotations

import pytest
from shapely.geometry import Point

from bimnav.app.server import views
from bimnav.app.server.session import OperatorSession
from bimnav.errors import BimnavError, NoRouteError
from bimnav.geometry.messages import UwbRange
from bimnav.navigation import Mode, Site
from small_buildings import two_floors, two_rooms


@pytest.fixture
def session():
    return OperatorSession(Site(two_rooms()), localization="truth")


def test_a_building_without_a_scenario_starts_in_a_room_of_its_lowest_storey_and_has_no_study_task(session):
    assert session.placed.storey == "L0" and session.study.task is None
    assert views.study(session).model_dump() == {"task": None, "running": False, "participant": None, "mode": None}
    with pytest.raises(BimnavError, match="no study task"):
        session.study.start("p1", "semantic")
    assert session.study.click("move") is False and session.study.log.rows == []


def test_the_beacon_panel_lists_who_was_heard_and_locates_only_a_heard_beacon_of_known_height(session):
    before = session.version
    session.beacons.listen([UwbRange(1.0, "B7", 3.21, 1.0, 1.0, 0.3), UwbRange(1.05, "B7", 3.2, 1.0, 1.0, 0.3)])
    (heard,) = views.beacons(session).beacons
    assert (heard.id, heard.ranges, heard.last_range_m, heard.height_m, heard.asset) == ("B7", 2, 3.2, None, None)
    with pytest.raises(BimnavError, match="has not been heard"):
        session.beacons.locate("B8")
    with pytest.raises(BimnavError, match="give height_m"):
        session.beacons.locate("B7")
    session.beacons.locate("B7", height_m=1.2)
    assert views.state(session).survey.phase == "listening" and session.version > before
    session.beacons.reset()
    assert views.beacons(session).beacons == [] and views.state(session).survey is None


def test_the_session_plans_moves_and_refuses_what_it_cannot_reach(session):
    session.plan("East")
    state = views.state(session)
    assert [room.label for room in state.route.rooms] == ["West", "East"] and state.mission.mode == Mode.SEMANTIC
    session.move()
    assert views.state(session).mission.state.value == "MOVING"
    session.stop()
    with pytest.raises(NoRouteError, match="outside the storey's map"):
        session.plan((500.0, 500.0), mode="basic")


def test_the_views_of_a_robot_on_the_truth_leave_out_the_estimator(session):
    localization = views.state(session).model_dump(mode="json")["localization"]
    assert localization["source"] == "truth" and "lost" not in localization and "kidnaps" not in localization
    (door,) = views.site_map(session).doors
    assert (door.id, door.spaces, door.closed) == ("D1", ["W", "E"], False)
    assert door.label == session.building.door("D1").label
    session.site.set_door_closed("D1")
    assert views.site_map(session).doors[0].closed and views.path(session).version == session.version


def test_the_session_follows_the_robot_upstairs_after_the_operator_carried_it_and_said_continue():
    site = Site(two_floors())
    site.set_out_of_service("LF")
    site.set_handover_allowed(True)
    session = OperatorSession(site, start_room="Hall", localization="truth")

    def tick_until(done, max_ticks=4000):
        for _ in range(max_ticks):
            session._tick(session.runtime.dt_s)
            if done():
                return
        raise AssertionError(views.state(session).mission)

    session.move("Office")
    tick_until(lambda: session.runtime.awaiting_operator)
    mission = views.state(session).mission
    assert (mission.state.value, mission.awaiting_operator, mission.storey) == ("CHANGING_STOREY", True, "L0")
    assert mission.reason.startswith("waiting for the operator: carry the robot by Stair A")
    assert views.storey_state(session).storey == "L0"
    session.continue_handover()
    tick_until(lambda: session.runtime.state.value == "SUCCEEDED")
    assert views.storey_state(session).storey == session.storey == "L1" == views.site_map(session).storey
    assert views.state(session).mission.awaiting_operator is False
    office = session.building.space("Office").footprint.buffer(1.5)  # the trail is the new storey's only
    assert session.trail and all(office.union(session.building.space("Stair 1").footprint).contains(Point(p))
                                 for p in session.trail)
    with pytest.raises(BimnavError, match="no hand-over is waiting"):
        session.continue_handover()
