"""The storey context factory: one storey's rooms, planners, coverage, obstacle memory and finders,
and the observers fed in order; the runtime reading its parts from the storey it is on."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.navigation import GroundTruthPose, MissionConfig, MissionRuntime, Mode, PlanningGrid, Site
from bimnav.navigation.deviation_finder import DeviationConfig, DeviationFinder
from bimnav.navigation.element_finder import ElementFinder, ElementFinderConfig
from bimnav.navigation.storey_context import StoreyContextFactory
from bimnav.sim import Simulator, build_world
from small_buildings import two_floors, two_rooms


@pytest.mark.parametrize("storey", ["L0", "L1"])
def test_a_storey_s_context_has_its_rooms_only_and_its_planning_grid_inflated_by_the_robot(storey):
    site = Site(two_floors())
    grid = site.grid(storey)
    context = StoreyContextFactory(site, MissionConfig())(grid, "poses")
    assert {s.id for s in context.rooms.spaces} == {s.id for s in site.building.spaces if s.storey == storey}
    assert set(context.planners) == {Mode.SEMANTIC, Mode.BASIC}
    expected = PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m)
    assert np.array_equal(context.planning.blocked, expected.blocked)
    assert context.observers == [context.coverage] and context.elements is None and context.deviations is None


def test_deviations_bring_the_elements_they_read_and_the_observers_come_in_their_order():
    site = Site(two_rooms())
    grid = site.grid("L0")
    context = StoreyContextFactory(site, MissionConfig(), deviations=DeviationConfig())(grid, "poses")
    assert isinstance(context.elements, ElementFinder) and isinstance(context.deviations, DeviationFinder)
    assert context.observers == [context.coverage, context.elements, context.deviations]
    only_elements = StoreyContextFactory(site, MissionConfig(), elements=ElementFinderConfig(min_scans=3))(grid, "p")
    assert only_elements.deviations is None and only_elements.elements.config.min_scans == 3


def test_the_runtime_reads_the_parts_of_its_storey_and_takes_a_new_pose_source():
    site = Site(two_rooms())
    grid = site.grid("L0")
    sim = Simulator(build_world(site.building, grid), Pose2D(1.0, 2.0, 0.0), robot=site.robot)
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim))
    assert runtime.grid is grid and runtime.room_at(1.0, 2.0).id == "W" and runtime.room_at(6.0, 2.0).id == "E"
    other = GroundTruthPose(sim)
    runtime.poses = other
    assert runtime.poses is other
    before = runtime.planning
    site.set_door_closed("D1")  # the grid's cells filled: the planning grid is made again
    assert runtime.planning is not before
    assert runtime.planning.blocked.sum() > before.blocked.sum()
