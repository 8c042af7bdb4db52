"""The wall check on two rooms: scans of the walls as built leave every wall standing; the same beams
with nothing returned say the walls the robot saw through from several poses were not built."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.navigation import Site
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_finder import DeviationFinder
from bimnav.navigation.deviation_record import WALL_NOT_BUILT
from bimnav.sim import Simulator, build_world
from conftest import scans_standing_at
from small_buildings import two_rooms

POSES = [(1.2, 1.2, 0.0), (2.8, 1.2, 1.0), (2.8, 2.8, 2.0), (1.2, 2.8, 3.0)]  # in the West room, 1.6 m apart


def judged(seed: int, *, seen_through: bool):
    site = Site(two_rooms())
    grid = site.grid("L0")
    check = DeviationFinder(site, grid, config=DeviationConfig()).walls
    sim = Simulator(build_world(site.building, grid), Pose2D(*POSES[0]), robot=site.robot, seed=seed)
    for pose, scan in scans_standing_at(sim, POSES, dwell_s=1.0):
        if seen_through:  # the beams as they were, none returned: no wall where the model has them
            scan = replace(scan, ranges_m=np.full_like(scan.ranges_m, np.inf))
        check.view_from(pose)
        check.judge(pose, scan, sim.time_s)
    return check


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_walls_as_built_stand_and_none_is_said_not_built(seed):
    check = judged(seed, seen_through=False)
    verdicts = {check.walls[i].id: confidence for i, confidence, _, _ in check.walls_not_built()}
    assert {"west", "south", "north"} <= set(verdicts) and all(c < 0 for c in verdicts.values())
    found, standing = check.deviations(10.0)
    assert found == {} and f"{WALL_NOT_BUILT}:west" in standing


@pytest.mark.parametrize("seed", [0, 1])
def test_walls_seen_through_from_several_poses_were_not_built(seed):
    check = judged(seed, seen_through=True)
    found, standing = check.deviations(10.0)
    west = found[f"{WALL_NOT_BUILT}:west"]
    assert {"west", "south", "north"} <= {d.element for d in found.values()} and not standing
    assert west.global_ids == ("west", "W") and 0.5 < west.confidence <= 1.0
    assert west.evidence["beams_returned"] == 0 and west.evidence["beams_through"] > 0
    assert west.evidence["bins_absent"] == west.evidence["bins_judged"] >= DeviationConfig().min_absent_bins
    assert len(west.evidence["poses"]) >= 2  # several views, 0.4 m apart or more
