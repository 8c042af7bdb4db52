"""Particle filter speed: one full update (odometry motion, 60-beam likelihood field, resampling)
with 2000 particles — bimnav's fused kernel (the whole update in one compiled call), its step-by-step
reference path, and a plain numpy implementation of the same model, side by side; and a whole
mission with localization in the loop against the wall clock.
Goals: ≥ 2,000 updates/s on one core (issue #21); the mission ≥ 60× real time.

    python benchmarks/bench_localization.py [--repeat N]
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from _timing import compare  # noqa: E402
from bimnav.geometry import Pose2D  # noqa: E402
from bimnav.grid import build_occupancy_grid  # noqa: E402
from bimnav.ifc import load_building  # noqa: E402
from bimnav.ifc.demo import write_demo_building  # noqa: E402
from bimnav.localization import AmclConfig, LocalizedPose, ParticleFilter  # noqa: E402
from bimnav.navigation import MissionRuntime, Site  # noqa: E402
from bimnav.sim import Simulator, demo_world  # noqa: E402


def numpy_update(pf: ParticleFilter, rng, step, ranges, angles) -> None:
    """The same model in plain numpy: sample the odometry model, weigh by the likelihood field, resample."""
    c = pf.config
    p = pf.particles
    d_rot1, d_trans, d_rot2 = step
    n = len(p)
    noise = rng.standard_normal((n, 3))
    n1, n2 = (min(abs(r), math.pi - abs(r)) for r in (d_rot1, d_rot2))  # backing up is no half turn
    r1 = d_rot1 - math.sqrt(c.alpha1 * n1 ** 2 + c.alpha2 * d_trans ** 2) * noise[:, 0]
    t = d_trans - math.sqrt(c.alpha3 * d_trans ** 2 + c.alpha4 * (n1 ** 2 + n2 ** 2)) * noise[:, 1]
    r2 = d_rot2 - math.sqrt(c.alpha1 * n2 ** 2 + c.alpha2 * d_trans ** 2) * noise[:, 2]
    yaw = p[:, 2] + r1
    p[:, 0] += t * np.cos(yaw)
    p[:, 1] += t * np.sin(yaw)
    p[:, 2] = np.arctan2(np.sin(yaw + r2), np.cos(yaw + r2))
    ok = ranges < c.laser_max_range_m
    a = p[:, 2:3] + angles[ok][None, :]
    frame = pf.grid.frame
    cx = np.floor((p[:, :1] + ranges[ok] * np.cos(a) - frame.origin_x_m) / frame.resolution_m).astype(int)
    cy = np.floor((p[:, 1:2] + ranges[ok] * np.sin(a) - frame.origin_y_m) / frame.resolution_m).astype(int)
    inside = (cx >= 0) & (cy >= 0) & (cx < frame.cols) & (cy < frame.rows)
    # the field's cell: the distance codes of a beam come in by the nearest surface and of one gone
    # through it, chosen by the beam's direction against the gradient's (ParticleFilter's packing)
    v = pf.field[np.clip(cy, 0, frame.rows - 1), np.clip(cx, 0, frame.cols - 1)].astype(np.int64)
    heading = np.floor(a * (128 / math.pi) + 64 + 512).astype(np.int64)
    code = np.where(((heading - (v >> 16)) & 255) < 128, (v >> 8) & 255, v & 255)
    pz3 = np.where(inside, pf.pz_table[code], pf.pz_table[-1])
    w = pf.weights * (1.0 + pz3.sum(axis=1))
    w /= w.sum()
    positions = (rng.uniform(0, 1.0 / n) + np.arange(n) / n)
    pf.particles = p[np.minimum(np.searchsorted(np.cumsum(w), positions), n - 1)]
    pf.weights = np.full(n, 1.0 / n)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    grid = build_occupancy_grid(building)
    sim = Simulator(demo_world(building, grid, walker=False), Pose2D(2.0, 12.0, 0.0), seed=0)
    scan = sim.scan()
    config = AmclConfig(min_particles=2000, max_particles=2000)
    ours, theirs = ParticleFilter(grid, config=config, seed=1), ParticleFilter(grid, config=config, seed=1)
    stepwise = ParticleFilter(grid, config=config, seed=1, fused=False)
    for pf in (ours, theirs, stepwise):
        pf.initialize(Pose2D(2.0, 12.0, 0.0))
    ranges, angles = scan.ranges_m[::6].copy(), scan.angles_rad[::6].copy()
    rng = np.random.default_rng(2)

    def updater(pf: ParticleFilter):
        odometry = [0.0]
        pf.predict(2.0, 12.0, 0.0)

        def update() -> None:
            odometry[0] += 0.26
            pf.predict(2.0 + odometry[0], 12.0, 0.0)
            pf.correct(scan, force=True)
        return update

    medians = compare({"peer: plain numpy, same model": lambda: numpy_update(theirs, rng, (0.0, 0.26, 0.0), ranges, angles),
                       "bimnav, step by step (fused=False)": updater(stepwise),
                       "bimnav ParticleFilter (one fused kernel)": updater(ours)}, repeat=args.repeat * 10)
    print("\nOne full particle-filter update, 2000 particles, 60 beams, one core")
    print(f"  {'case':<44} {'median ms':>10} {'updates/s':>10} {'ratio':>7}")
    for name, median in medians.items():
        print(f"  {name:<44} {median * 1e3:10.2f} {1 / median:10.0f} {median / medians['peer: plain numpy, same model']:7.3f}")
    print("  goal: bimnav >= 2000 updates/s")

    speedups = []
    for seed in range(3):
        grid = build_occupancy_grid(building)
        start = Pose2D(2.0, 12.0, 0.0)
        sim = Simulator(demo_world(building, grid), start, seed=seed)
        pose = LocalizedPose(grid, start, mode="bridge", seed=seed)
        runtime = MissionRuntime(Site(building), grid, sim, pose)
        runtime.move("CORRIDOR EST")
        started = time.perf_counter()
        report = runtime.run(max_time_s=300)
        speedups.append(report.sim_time_s / (time.perf_counter() - started))
    print(f"\nWhole mission with the bridge in the loop (3 seeds): median {statistics.median(speedups):.1f}× real time")
    print("  peer: the wall clock (1.0×); goal: >= 60× real time")


if __name__ == "__main__":
    main()
