"""the particle filter in the test room's west end, by W-OUEST (0.3 m of concrete).

A likelihood field that measures a beam's end to the *nearest* surface scores a beam gone through a
wall, ending on or just past its far side, as well as one that stopped on its near side: a pose a
wall's thickness short of the truth fits as well as the truth for the beams on that wall (a second
mode, the thin wall's ghost). AMCL's cloud, at Nav2's alphas some 0.3 m wide, straddles both and
its mean sat 0.12–0.15 m west of the truth while the robot zigzagged round beacon A4, which placed
A4 0.15–0.18 m off. The field now measures from the surface a beam came in by.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.grid import build_occupancy_grid
from bimnav.localization import ParticleFilter, _kernels
from bimnav.navigation import ControllerConfig, PurePursuit
from bimnav.sim import Simulator, demo_world

# round beacon A4 (6.0, 7.3) in SALLE D'ESSAI's west end, clear of BOX-HIGH (6.5–7.5 × 5.1–5.9), and back
ZIGZAG = [(9.0, 5.0), (6.0, 4.4), (4.6, 5.2), (6.0, 6.0), (4.6, 6.8), (6.0, 7.3), (4.6, 6.8), (6.0, 6.0),
          (4.6, 5.2), (6.0, 4.4)]


def _path(points, step_m=0.05):
    out = []
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        n = max(1, int(math.dist((x0, y0), (x1, y1)) / step_m))
        out += [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n)]
    return np.array(out + [points[-1]])


def _weights(pf, poses, scan):
    c, frame = pf.config, pf.grid.frame
    step = max(1, len(scan.ranges_m) // c.max_beams)
    return _kernels.likelihood_weights(np.array(poses, dtype=float), pf.field, pf.pz_table, frame.resolution_m,
                                       frame.origin_x_m, frame.origin_y_m, np.ascontiguousarray(scan.ranges_m[::step]),
                                       np.ascontiguousarray(scan.angles_rad[::step]), c.laser_max_range_m)


def test_a_pose_a_walls_thickness_short_of_the_truth_does_not_fit(demo_building):
    """The likelihood of poses shifted west of the truth towards W-OUEST falls all the way: no second
    peak where the beams on the wall end past its far side (the old field rose again 0.3–0.4 m west,
    to within 10 % of the truth's weight for those beams)."""
    grid = build_occupancy_grid(demo_building)
    pf = ParticleFilter(grid, seed=0)
    shifts = np.arange(0.0, 0.55, 0.05)
    total = np.zeros(len(shifts))
    for i, (x, y, yaw) in enumerate([(4.8, 5.0, 0.3), (5.2, 6.6, 2.0), (5.6, 4.4, -2.5), (4.9, 7.0, math.pi)]):
        sim = Simulator(demo_world(demo_building, grid, walker=False), Pose2D(x, y, yaw), seed=i)
        scan = sim.scan()
        w = _weights(pf, [(x - d, y, yaw) for d in shifts], scan)
        total += np.log(w)
    assert np.all(np.diff(total) < 0), np.round(total - total[0], 2)  # falls at every step west
    assert total[-1] - total[0] < -2.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_particle_filter_is_not_pulled_west_round_a4(demo_building, seed):
    """The particle filter alone (AMCL's gating and alphas, the boxes in the room), the robot steered on
    the truth round A4: its estimate in the west end is within 3 cm of the truth on average in x (it was
    0.12–0.15 m west on every seed) and 5 cm RMS."""
    grid = build_occupancy_grid(demo_building)
    start = Pose2D(9.0, 5.0, math.pi)
    sim = Simulator(demo_world(demo_building, grid, walker=False), start, seed=seed)
    pf = ParticleFilter(grid, seed=seed)
    pf.initialize(start)
    controller = PurePursuit(_path(ZIGZAG + ZIGZAG[1:]), ControllerConfig(max_speed_mps=0.4, goal_tolerance_m=0.2))
    errors = []
    last_scan = -1.0
    while controller.remaining_m > 0.25 and sim.time_s < 200:
        odometry = sim.odometry()
        pf.predict(odometry.x_m, odometry.y_m, odometry.yaw_rad)
        scan = sim.scan()
        if scan is not None and scan.time_s > last_scan:
            last_scan = scan.time_s
            if pf.correct(scan):
                estimate, truth = pf.estimate()[0], sim.true_pose()
                if truth.x_m < 7.0:  # the west end
                    errors.append((estimate.x_m - truth.x_m, estimate.y_m - truth.y_m))
        sim.send_velocity(*controller.command(sim.true_pose()))
        sim.advance(0.05)
    e = np.array(errors)
    assert sim.collisions == 0 and len(e) > 100  # the pattern was driven
    assert abs(e[:, 0].mean()) < 0.03 and abs(e[:, 1].mean()) < 0.03
    assert np.sqrt(np.mean(np.sum(e ** 2, axis=1))) < 0.05


def test_an_end_past_a_wall_is_measured_from_the_side_the_beam_came_in_by(demo_building):
    """Across W-OUEST (x 3.85–4.15) from the test room, along a beam going west: the distance the field
    scores grows with the depth past the near surface (4.15), through the wall and beyond it, while the
    nearest-surface distance falls again past the wall's middle."""
    grid = build_occupancy_grid(demo_building)
    pf = ParticleFilter(grid, seed=0)
    frame = grid.frame
    xs = np.arange(4.125, 3.4, -0.05)  # cell centres, from the near surface westwards
    cells = frame.to_cells(np.column_stack([xs, np.full(len(xs), 5.5)]))
    field = pf.field[cells[:, 0], cells[:, 1]].astype(np.int64)
    gradient = (field >> 16) & 255  # 256ths of a turn
    through = np.abs(gradient - 128) < 64  # within a quarter turn of west (128 of 256)
    scored = pf.pz_table[np.where(through, (field >> 8) & 255, field & 255)]
    assert np.all(np.diff(scored) < 0)  # pz³ only falls, the deeper the end
    nearest = pf.distance[cells[:, 0], cells[:, 1]]
    assert nearest[6] < nearest[2]  # … where the nearest surface's distance had come back down
