"""Missions out of a tight room: an L-shaped room of some 7 m² written as a real IFC file (no IfcSpace:
its rooms derived), a solid block in one corner, the robot set down 0.35 m from the block facing
each way, a 1.83 m double door out to the hall. The robot must pull out and go, in both modes, on
every seed: the block and the walls beside it are the BIM's, and the way out is free."""

from __future__ import annotations

import math

import pytest
from shapely.geometry import Point

from bimnav.app.services.twin import Twin, twin_site, twin_storeys
from bimnav.building.robot_spec import JACKAL
from bimnav.geometry import Pose2D
from bimnav.grid import RoomIndex
from bimnav.ifc import load_building
from bimnav.localization import LocalizedPose
from bimnav.navigation import MissionRuntime, MissionState, Mode
from bimnav.sim import Simulator, TrialScore, scenario_world
from tight_rooms import write_l_room

# (the block's corner, where the robot stands): 0.35 m from the block, at least 0.45 m from the walls
STARTS = [("NW", (1.05, 6.55)), ("NW", (0.6, 6.15)), ("SW", (2.55, 4.6))]
HEADINGS = (0.0, math.pi / 2, math.pi, -math.pi / 2)


@pytest.fixture(scope="module")
def buildings(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tight")
    return {corner: load_building(write_l_room(folder / f"l-{corner}.ifc", corner=corner)) for corner in ("NW", "SW")}


def _mission(building, pose: Pose2D, mode: Mode, seed: int):
    """The twin's mission from ``pose`` to the hall, steering on the BIM-aware localizer."""
    site = twin_site(building, state=None, robot=JACKAL)
    try:
        grid = site.grid(building.storeys[0].id)
        simulator = Simulator(scenario_world(building, grid), pose, seed=seed, robot=site.robot)
        poses = LocalizedPose(grid, pose, seed=seed)
        rooms = RoomIndex(grid.frame, list(building.spaces))
        score = TrialScore(simulator, rooms, lambda: site.conditions.hazards)
        runtime = MissionRuntime(site, grid, simulator, poses, storeys=twin_storeys(site, simulator, score, seed=seed))
        twin = Twin(site, runtime, simulator, score)
        hall = max(building.spaces, key=lambda s: s.area_m2)
        runtime.move(hall.id, mode=mode)
        return twin.run(max_time_s=120.0), hall, simulator.true_pose()
    finally:
        site.close()


def test_the_tight_room_is_as_described(buildings):
    for corner, (x, y) in STARTS:
        building = buildings[corner]
        small = min(building.spaces, key=lambda s: s.area_m2)
        block = next(c for c in building.columns if c.name == "BLOCK")
        assert 6.5 < small.area_m2 < 8.0 and small.footprint.contains(Point(x, y))
        assert block.footprint.distance(Point(x, y)) == pytest.approx(0.35, abs=1e-9)
        assert [round(d.width_m, 2) for d in building.doors] == [1.83]


@pytest.mark.slow
@pytest.mark.parametrize("mode", [Mode.SEMANTIC, Mode.BASIC])
@pytest.mark.parametrize("seed", range(5))
def test_a_mission_out_of_the_tight_room_succeeds_whichever_way_the_robot_faces(buildings, mode, seed):
    failed = []
    for corner, (x, y) in STARTS:
        for heading in HEADINGS:
            report, hall, end = _mission(buildings[corner], Pose2D(x, y, heading), mode, seed)
            if report.outcome != MissionState.SUCCEEDED or not hall.footprint.contains(Point(end.x_m, end.y_m)):
                failed.append((corner, x, y, round(heading, 2), report.outcome.value, report.reason,
                               round(report.distance_m, 2)))
            assert report.collisions == 0
    assert failed == []
