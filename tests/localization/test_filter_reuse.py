"""What the particle filter keeps instead of making again: its likelihood field (shared by maps alike)
and its cluster estimate (until the particles change) are what making them afresh gives."""

from __future__ import annotations

import numpy as np

from bimnav.grid import build_occupancy_grid
from bimnav.localization import ParticleFilter


def test_the_filter_s_field_is_the_same_made_once_or_afresh(demo_building):
    from bimnav.grid.cache import CACHE

    grid = build_occupancy_grid(demo_building)
    shared = ParticleFilter(grid)
    CACHE.clear()
    fresh = ParticleFilter(grid)
    assert np.array_equal(shared.field, fresh.field) and np.array_equal(shared.distance, fresh.distance)
    other = grid.copy()
    other.occupied[grid.frame.to_cell(20.0, 10.0)] = True  # another map: another field
    assert not np.array_equal(ParticleFilter(other).distance, shared.distance)


def test_the_estimate_kept_between_updates_is_the_one_made_afresh(demo_building):
    """The cluster's estimate is kept until the particles move or are weighed: over a drive, asked for
    at every step, it is the one computed from the particles as they are (and it moves with them)."""
    from bimnav.geometry import Pose2D
    from bimnav.sim import Simulator, demo_world

    grid = build_occupancy_grid(demo_building)
    sim = Simulator(demo_world(demo_building, grid, walker=False), Pose2D(9.0, 4.0, 0.0), seed=4)
    pf = ParticleFilter(grid, seed=4)
    pf.initialize(Pose2D(9.0, 4.0, 0.0))
    seen = set()
    for step in range(300):
        sim.send_velocity(0.1, 0.5)  # a small circle in SALLE D'ESSAI
        sim.advance(0.1)
        odom = sim.odometry()
        pf.predict(odom.x_m, odom.y_m, odom.yaw_rad)
        if sim.scan() is not None:
            pf.correct(sim.scan())  # at AMCL's update distance
        kept = pf.estimate()
        pf._cluster_estimate = None
        afresh = pf.estimate()
        assert kept[0] == afresh[0] and np.array_equal(kept[1], afresh[1]), step
        seen.add(round(kept[0].x_m, 6))
    assert sim.collisions == 0 and pf.updates > 20 and len(seen) > 20
