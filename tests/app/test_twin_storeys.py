"""A mission across storeys in the twin on a real model: Office_A, Level 1 to Level 2 by its stairs for
a legged robot, steered by the BIM-aware localization started again at the stair's landing upstairs."""

from __future__ import annotations

import ifcopenshell
import numpy as np

from bimnav.app.twin import digital_twin
from bimnav.building.robot import LEGGED
from bimnav.navigation import MissionState, Site
from conftest import shared_ifc


def test_a_legged_robot_climbs_office_a_s_stairs_from_a_level_1_corridor_to_a_level_2_one(load_real):
    building = load_real("Office_A_20110811.ifc")
    model = ifcopenshell.open(shared_ifc("Office_A_20110811.ifc"))
    levels = {s.Name: s.GlobalId for s in model.by_type("IfcBuildingStorey")}
    stairs = {s.GlobalId for s in model.by_type("IfcStair")}
    site = Site(building, robot=LEGGED)
    twin = digital_twin(site, building.space("121"), localization="bridge")
    runtime = twin.runtime
    runtime.move("201")
    trail: dict[str, list[tuple[float, float]]] = {}
    order: list[str] = []
    errors: list[float] = []

    def watch(r):
        storey = r.grid.storey
        if not order or order[-1] != storey:
            order.append(storey)
        trail.setdefault(storey, []).append(twin.simulator.true_pose().xy)
        errors.append(float(np.hypot(*np.subtract(r.poses.pose().xy, twin.simulator.true_pose().xy))))

    report = twin.run(on_tick=watch, max_time_s=300)
    assert report.outcome == MissionState.SUCCEEDED, report.reason
    assert order == [levels["Level 1"], levels["Level 2"]] == report.storeys
    (stair,) = report.connectors
    assert stair in stairs
    assert report.rooms_visited == ["121 · CORRIDOR", "S101 · STAIR", "S201 · STAIR", "201 · CORRIDOR"]
    assert report.collisions == 0
    for storey, points in trail.items():  # every cell of the truth's trail free on its own storey's grid
        grid = site.grid(storey)
        cells = np.array([grid.frame.to_cell(x, y) for x, y in points])
        assert not (grid.occupied[cells[:, 0], cells[:, 1]] | grid.unknown[cells[:, 0], cells[:, 1]]).any(), storey
    # the estimate was started again at the landing upstairs and stayed on the robot there
    upstairs = len(trail[levels["Level 2"]])
    assert max(errors[-upstairs:]) < 0.5
