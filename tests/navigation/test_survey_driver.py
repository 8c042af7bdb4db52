"""The survey driver on the demo's twin: legs driven in order, a stop that cannot be reached or takes too
long given up with why and the survey going on, a stop whose room is seen already passed over, the end
dock's leg deciding whether it is home, and Stop keeping it to resume."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.services.twin import digital_twin, start_pose, twin_site
from bimnav.building.robot_spec import JACKAL
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.navigation import Localization, MissionState
from bimnav.navigation.survey_driver import SurveyDriver, SurveyState
from bimnav.survey import RoomViewpoints, SurveyPlan, SurveyStop


@pytest.fixture
def twin(demo_building):
    site = twin_site(demo_building, state=None, robot=JACKAL)
    yield digital_twin(site, demo_building.space("CORRIDOR OUEST"), localization=Localization.TRUTH)
    site.close()


def _stop(twin, room: str | None, xy) -> SurveyStop:
    room_id = twin.site.building.space(room).id if room else None
    return SurveyStop(room_id, Pose2D(*xy), twin.grid.frame.to_cell(*xy))


def _plan(twin, stops, rooms) -> SurveyPlan:
    asked = tuple(RoomViewpoints(twin.site.building.space(r).id, r, 0.9, np.zeros((0, 2), int), (), 0.0, 0.0, 1)
                  for r in rooms)
    return SurveyPlan(tuple(stops), 0.0, asked, {})


def _index(twin) -> RoomIndex:
    return RoomIndex(twin.grid.frame, [s for s in twin.site.building.spaces if s.storey == twin.grid.storey])


def test_legs_are_driven_in_order_and_a_failed_one_is_given_up_with_why(twin):
    dock = start_pose(twin.site, twin.grid, twin.site.building.space("CORRIDOR OUEST"))
    hall = twin.site.building.space("HALL CENTRAL").interior_point
    shut = twin.site.building.space("LOCAL TECHNIQUE")
    for door in twin.site.building.doors:
        if shut.id in door.spaces:
            twin.site.set_door_closed(door.id)  # no path reaches its floor
    plan = _plan(twin, [_stop(twin, None, dock.xy), _stop(twin, "HALL CENTRAL", hall),
                        _stop(twin, "LOCAL TECHNIQUE", shut.interior_point), _stop(twin, None, dock.xy)],
                 ["HALL CENTRAL", "LOCAL TECHNIQUE"])
    passed = []
    driver = SurveyDriver(twin.runtime, plan, _index(twin), coverage=0.9,
                          on_stop=lambda d: passed.append((d.next, twin.runtime.state)))
    driver.run()
    assert driver.state == SurveyState.ENDED and driver.home
    assert [n for n, _ in passed] == [1, 2, 3]  # each stop once, in the plan's order
    assert list(driver.failures) == [shut.id]
    assert driver.failures[shut.id].startswith("LOCAL TECHNIQUE: a viewpoint was not reached: ")
    pose = twin.simulator.true_pose()
    assert np.hypot(pose.x_m - dock.x_m, pose.y_m - dock.y_m) < 0.5  # back at the dock
    assert driver.shares()[twin.site.building.space("HALL CENTRAL").id] > 0.5


def test_a_leg_past_its_limit_is_given_up_with_why(twin):
    dock = start_pose(twin.site, twin.grid, twin.site.building.space("CORRIDOR OUEST"))
    far = twin.site.building.space("CORRIDOR EST").interior_point
    plan = _plan(twin, [_stop(twin, None, dock.xy), _stop(twin, "CORRIDOR EST", far), _stop(twin, None, dock.xy)],
                 ["CORRIDOR EST"])
    driver = SurveyDriver(twin.runtime, plan, _index(twin), coverage=0.9, leg_limit_s=5.0)
    driver.run()
    east = twin.site.building.space("CORRIDOR EST").id
    assert driver.failures[east] == "CORRIDOR EST: a viewpoint was not reached: not there after 5 s"
    assert driver.state == SurveyState.ENDED and driver.next == 2


def test_a_stop_whose_room_is_seen_already_is_passed_over(twin, monkeypatch):
    dock = start_pose(twin.site, twin.grid, twin.site.building.space("CORRIDOR OUEST"))
    hall = twin.site.building.space("HALL CENTRAL").interior_point
    plan = _plan(twin, [_stop(twin, None, dock.xy), _stop(twin, "HALL CENTRAL", hall),
                        _stop(twin, "CORRIDOR OUEST", dock.xy), _stop(twin, None, dock.xy)],
                 ["HALL CENTRAL", "CORRIDOR OUEST"])
    legs = []
    move = twin.runtime.move
    monkeypatch.setattr(twin.runtime, "move", lambda goal, **options: (legs.append(goal), move(goal, **options)))
    driver = SurveyDriver(twin.runtime, plan, _index(twin), coverage=0.2)
    driver.run()
    # the robot crossed CORRIDOR OUEST on its way to the hall, seeing a fifth of it: that stop is not driven
    assert driver.shares()[twin.site.building.space("CORRIDOR OUEST").id] >= 0.2 and driver.home
    assert legs == [hall, dock.xy]


def test_stop_cancels_the_leg_and_keeps_the_survey_to_resume(twin):
    dock = start_pose(twin.site, twin.grid, twin.site.building.space("CORRIDOR OUEST"))
    hall = twin.site.building.space("HALL CENTRAL").interior_point
    plan = _plan(twin, [_stop(twin, None, dock.xy), _stop(twin, "HALL CENTRAL", hall), _stop(twin, None, dock.xy)],
                 ["HALL CENTRAL"])
    driver = SurveyDriver(twin.runtime, plan, _index(twin), coverage=0.9)
    driver.step()
    assert twin.runtime.state == MissionState.MOVING and driver.current.room_id is not None
    for _ in range(20):
        twin.runtime.tick()
        driver.step()
        twin.runtime.robot.advance(twin.runtime.dt_s)
    driver.stop()
    twin.runtime.tick()
    driver.step()  # stopped: it starts no leg
    assert driver.state == SurveyState.STOPPED and twin.runtime.state == MissionState.CANCELED
    assert driver.next == 0 and not driver.home and driver.failures == {}
