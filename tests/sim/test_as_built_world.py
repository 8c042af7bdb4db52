"""A twin that differs from its model: the robot plans on the design's grid and drives in the as-built
world (``bimnav demo-building --as-built``). The oracle is the layout's list of differences."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from shapely import wkt

from bimnav.building import demo as layout
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import GroundTruthPose, MissionRuntime, Site
from bimnav.navigation.element_finder import ElementFinderConfig
from bimnav.sim import Simulator, as_built_world
from bimnav.sim._raycast import FREE, WALL


@pytest.fixture(scope="module")
def as_built(tmp_path_factory):
    return load_building(write_demo_building(tmp_path_factory.mktemp("as-built") / "asbuilt.ifc", as_built=True))


def test_the_as_built_world_has_what_was_built_on_the_design_frame(demo_building, as_built):
    site = Site(demo_building)
    grid = site.grid()
    world = as_built_world(as_built, grid, band_m=site.robot.obstacle_band_m)
    assert world.grid.frame == grid.frame
    at = grid.frame.to_cell
    assert world.static[at(22.0, 10.5)] == WALL and not grid.occupied[at(22.0, 10.5)]  # the extra partition
    assert world.static[at(18.0, 17.0)] == FREE and grid.occupied[at(18.0, 17.0)]  # the partition not built
    for pallets in layout.AS_BUILT_BOXES:
        assert world.static[at(*pallets.centre)] == WALL and not grid.occupied[at(*pallets.centre)]


def test_the_lidar_in_the_hall_stops_at_the_partition_the_design_lacks(demo_building, as_built):
    site = Site(demo_building)
    grid = site.grid()
    sim = Simulator(as_built_world(as_built, grid, band_m=site.robot.obstacle_band_m, walkers=False),
                    Pose2D(16.0, 10.5, 0.0), seed=0)
    sim.advance(0.2)
    scan = sim.scan()
    ahead = scan.ranges_m[min(range(len(scan.angles_rad)), key=lambda i: abs(math.remainder(scan.angles_rad[i], math.tau)))]
    assert 5.5 < ahead < 6.0  # 22 m less half the partition's 0.15 m, from x = 16 m


def test_a_model_of_another_floor_is_refused(demo_building, as_built):
    site = Site(demo_building)
    with pytest.raises(BimnavError, match="no storey"):
        as_built_world(replace(as_built, storeys=()), site.grid(), band_m=site.robot.obstacle_band_m)


@pytest.mark.slow  # a whole mission
def test_a_mission_planned_on_the_design_meets_the_partition_and_finds_it(demo_building, as_built):
    """From CORRIDOR OUEST to CORRIDOR EST the design's route crosses HALL CENTRAL; the as-built partition
    there turns the robot back, it goes round, and the partition becomes a newly seen element."""
    site = Site(demo_building)
    grid = site.grid()
    sim = Simulator(as_built_world(as_built, grid, band_m=site.robot.obstacle_band_m, walkers=False),
                    Pose2D(2.0, 12.0, 0.0), seed=0)
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim), elements=ElementFinderConfig())
    runtime.move("CORRIDOR EST")
    assert "HALL CENTRAL" in runtime.route.room_labels
    report = runtime.run(max_time_s=600)
    assert report.outcome == "SUCCEEDED", report.reason
    assert sim.collisions == 0 and report.replans >= 1
    found = [wkt.loads(e["footprint_wkt"]) for e in site.new_elements()]
    assert any(f.distance(wkt.loads("LINESTRING (22 8, 22 13)")) < 0.2 for f in found)


def test_the_twin_drives_in_the_world_it_is_given_and_plans_on_the_model(demo_building, as_built):
    """``digital_twin(world=...)`` (what ``simulate --world`` uses): the simulator holds the as-built
    partition across HALL CENTRAL, the runtime's grid does not, and the runtime records new elements."""
    from bimnav.app.services.twin import digital_twin

    site = Site(demo_building)
    twin = digital_twin(site, demo_building.space("CORRIDOR OUEST"), world=as_built, elements=ElementFinderConfig())
    at = twin.grid.frame.to_cell
    assert twin.simulator.world.static[at(22.0, 10.5)] == WALL and not twin.grid.occupied[at(22.0, 10.5)]
    assert twin.report().new_elements == []  # nothing seen yet
    plain = digital_twin(Site(demo_building), demo_building.space("CORRIDOR OUEST"))
    assert plain.simulator.world.static[at(22.0, 10.5)] == FREE
