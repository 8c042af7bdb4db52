"""Missions across storeys in the twin: on a real model, Office_A, Level 1 to Level 2 by its stairs for a
legged robot, steered by the BIM-aware localization started again at the stair's landing upstairs; on the
demo building with its upper floor, by the lift, and by the ramp while the lift is out of service."""

from __future__ import annotations

import ifcopenshell
import numpy as np
import pytest

from bimnav.app.services.twin import digital_twin
from bimnav.building.robot_spec import LEGGED
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import MissionState, Site
from conftest import shared_ifc


def _run_recording(twin, goal: str):
    """Run the mission to ``goal``: its report, the truth's trail on each storey, the storeys in the order
    driven, the estimate's error at each tick and the reasons the mission gave."""
    runtime = twin.runtime
    runtime.move(goal)
    trail: dict[str, list[tuple[float, float]]] = {}
    order: list[str] = []
    errors: list[float] = []
    reasons: list[str] = []

    def watch(r):
        storey = r.grid.storey
        if not order or order[-1] != storey:
            order.append(storey)
        truth = twin.simulator.true_pose().xy
        trail.setdefault(storey, []).append(truth)
        errors.append(float(np.hypot(*np.subtract(r.poses.pose().xy, truth))))
        if r.reason and (not reasons or reasons[-1] != r.reason):
            reasons.append(r.reason)

    return twin.run(on_tick=watch, max_time_s=400), trail, order, errors, reasons


def _assert_free_on_its_storey(site: Site, trail: dict[str, list[tuple[float, float]]]) -> None:
    for storey, points in trail.items():  # every cell of the truth's trail free on its own storey's grid
        grid = site.grid(storey)
        cells = np.array([grid.frame.to_cell(x, y) for x, y in points])
        assert not (grid.occupied[cells[:, 0], cells[:, 1]] | grid.unknown[cells[:, 0], cells[:, 1]]).any(), storey


def test_a_legged_robot_climbs_office_a_s_stairs_from_a_level_1_corridor_to_a_level_2_one(load_real):
    building = load_real("Office_A_20110811.ifc")
    model = ifcopenshell.open(shared_ifc("Office_A_20110811.ifc"))
    levels = {s.Name: s.GlobalId for s in model.by_type("IfcBuildingStorey")}
    stairs = {s.GlobalId for s in model.by_type("IfcStair")}
    site = Site(building, robot=LEGGED)
    twin = digital_twin(site, building.space("121"), localization="bridge")
    report, trail, order, errors, reasons = _run_recording(twin, "201")
    assert report.outcome == MissionState.SUCCEEDED, report.reason
    assert order == [levels["Level 1"], levels["Level 2"]] == report.storeys
    (stair,) = report.connectors
    assert stair in stairs
    assert reasons == [f"climbing stair {building.connection(stair).label} to Level 2"]
    assert report.rooms_visited == ["121 · CORRIDOR", "S101 · STAIR", "S201 · STAIR", "201 · CORRIDOR"]
    assert report.collisions == 0
    _assert_free_on_its_storey(site, trail)
    # the estimate was started again at the landing upstairs and stayed on the robot there
    upstairs = len(trail[levels["Level 2"]])
    assert max(errors[-upstairs:]) < 0.5


@pytest.fixture(scope="module")
def upper_demo(tmp_path_factory):
    path = write_demo_building(tmp_path_factory.mktemp("upper") / "demo-upper.ifc", upper_floor=True)
    return ifcopenshell.open(str(path)), load_building(path)


def test_the_demo_building_s_upper_floor_leaves_its_ground_floor_as_it_was(upper_demo, demo_building):
    model, building = upper_demo
    storeys = sorted(model.by_type("IfcBuildingStorey"), key=lambda s: s.Elevation)
    assert [(s.Name, s.Elevation) for s in storeys] == [("RDC", 0.0), ("R+1", 3.0)]
    ground = storeys[0].GlobalId

    def floor(b):
        return ({(s.id, s.label, round(s.area_m2, 6)) for s in b.spaces if s.storey == ground},
                {(d.id, d.spaces, d.centre) for d in b.doors if d.storey == ground},
                {(w.id, w.footprint.wkt) for w in b.walls if w.storey == ground})

    assert floor(building) == floor(demo_building)
    assert building.scenario == demo_building.scenario
    plain, upper = Site(demo_building).grid(ground), Site(building).grid(ground)
    changed = plain.occupied != upper.occupied
    if changed.any():  # only under the lift's cab and the ramp, if the grid draws them at all
        lift, ramp = (building.connection(e.GlobalId).footprint.buffer(0.3).bounds
                      for e in (model.by_type("IfcTransportElement")[0], model.by_type("IfcRamp")[0]))
        xy = upper.frame.to_world(np.argwhere(changed))
        inside = [any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in (lift, ramp)) for x, y in xy]
        assert all(inside)


@pytest.mark.parametrize("out_of_service", [None, "ASCENSEUR 1"])
def test_the_twin_goes_upstairs_in_the_demo_building_by_the_lift_and_by_the_ramp_when_the_lift_is_out(
        upper_demo, out_of_service):
    model, building = upper_demo
    levels = {s.Name: s.GlobalId for s in model.by_type("IfcBuildingStorey")}
    (lift,) = (e.GlobalId for e in model.by_type("IfcTransportElement") if e.PredefinedType == "ELEVATOR")
    (ramp,) = (e.GlobalId for e in model.by_type("IfcRamp"))
    site = Site(building)  # the Jackal: lifts and ramps, no stairs
    if out_of_service is not None:
        site.set_out_of_service(out_of_service)
    twin = digital_twin(site, building.space("CORRIDOR OUEST"), localization="bridge")
    report, trail, order, errors, reasons = _run_recording(twin, "PALIER R+1")
    assert report.outcome == MissionState.SUCCEEDED, report.reason
    assert order == [levels["RDC"], levels["R+1"]] == report.storeys
    if out_of_service is None:
        assert report.connectors == [lift]
        assert reasons == ["calling lift ASCENSEUR 1", "waiting for lift ASCENSEUR 1", "entering lift ASCENSEUR 1",
                           "riding lift ASCENSEUR 1 to R+1", "leaving lift ASCENSEUR 1 on R+1"]
        assert report.rooms_visited[-2:] == ["CORRIDOR EST", "PALIER R+1"]
    else:
        assert report.connectors == [ramp]
        assert reasons == ["driving ramp RAMPE 1 to R+1"]
        assert report.rooms_visited[-3:] == ["CORRIDOR EST", "BUREAU 301", "PALIER R+1"]  # the ramp lands there
    assert report.collisions == 0
    _assert_free_on_its_storey(site, trail)
    assert max(errors[-len(trail[levels["R+1"]]):]) < 0.5


def test_the_start_is_the_room_asked_else_the_lowest_storey_s_first_room():
    from bimnav.app.services.twin import start_name, start_place, storey_of
    from small_buildings import two_floors, two_rooms

    rooms = two_rooms()
    assert start_place(rooms, "East").id == "E" and start_place(rooms, None).id == "W"
    floors = two_floors()
    lowest = start_place(floors, None)
    assert storey_of(lowest) == "L0" and lowest.id in {"H0", "S0"}
    upstairs = start_place(floors, "Office")
    assert storey_of(upstairs) == "L1" and start_name(upstairs) == upstairs.label


def test_a_model_without_rooms_starts_on_its_lowest_walled_storey_and_one_without_walls_is_refused():
    from dataclasses import replace

    from bimnav.app.services.twin import start_name, start_place, storey_of
    from bimnav.errors import BimnavError
    from small_buildings import two_rooms

    bare = replace(two_rooms(), spaces=(), doors=())
    start = start_place(bare, None)
    assert storey_of(start) == "L0" and start_name(start) == "storey Ground"
    with pytest.raises(BimnavError, match="no rooms and no walls"):
        start_place(replace(bare, walls=()), None)


def test_the_start_pose_is_inside_its_room_clear_of_every_wall_by_the_robot_s_radius():
    from shapely.geometry import Point

    from bimnav.app.services.twin import start_pose
    from small_buildings import two_rooms

    building = two_rooms()
    site = Site(building)
    grid = site.grid("L0")
    for room in building.spaces:
        pose = start_pose(site, grid, room)
        where = Point(pose.x_m, pose.y_m)
        assert room.footprint.contains(where) and pose.yaw_rad == 0.0
        clearance = min(wall.footprint.distance(where) for wall in building.walls)
        assert clearance >= site.robot.circumscribed_radius_m - grid.frame.resolution_m, (room.id, clearance)


def test_a_trial_report_rounds_its_figures_and_names_its_outcome():
    from bimnav.app.services.twin import TrialReport

    report = TrialReport(MissionState.SUCCEEDED, "", 12.3456, 0.98765, 7.891, 33.33, 0, 0, ["A", "B"], 1)
    out = report.to_dict()
    assert out["outcome"] == "SUCCEEDED" and out["sim_time_s"] == 12.35 and out["wall_time_s"] == 0.988
    assert out["distance_m"] == 7.89 and out["explored_area_m2"] == 33.3 and out["rooms_visited"] == ["A", "B"]
