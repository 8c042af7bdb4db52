"""Particle filter speed: one full update (odometry motion, 60-beam likelihood field, resampling)
with 2000 particles — bimnav's fused kernel (the whole update in one compiled call), its step-by-step
reference path, and a plain numpy implementation of the same model, side by side, along a drive of
the twin recorded at AMCL's update distance (tracking) and with the filter lost (every update weighed
by one scan while the odometry goes on); and a whole mission with localization in the loop against
the wall clock.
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
from functools import partial  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from bimnav.geometry import Pose2D  # noqa: E402
from bimnav.grid import build_occupancy_grid  # noqa: E402
from bimnav.ifc import load_building  # noqa: E402
from bimnav.ifc.demo import write_demo_building  # noqa: E402
from bimnav.localization import AmclConfig, LocalizedPose, ParticleFilter  # noqa: E402
from bimnav.navigation import MissionRuntime, Site  # noqa: E402
from bimnav.navigation.robot_interface import GroundTruthPose  # noqa: E402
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


def record_drive(building, grid) -> list[tuple[tuple[float, float, float], object]]:
    """The twin driven CORRIDOR OUEST → CORRIDOR EST → BUREAU 201 on its truth, and the (odometry,
    scan) pair each time the odometry has moved AMCL's update distance (0.25 m or 0.2 rad) since the
    last: the updates a tracking filter makes on that drive."""
    start = Pose2D(2.0, 12.0, 0.0)
    sim = Simulator(demo_world(building, grid, walker=False), start, seed=0)
    runtime = MissionRuntime(Site(building), grid, sim, GroundTruthPose(sim))
    drive: list = []

    def take(_pose) -> None:
        odometry, scan = sim.odometry(), sim.scan()
        now = (odometry.x_m, odometry.y_m, odometry.yaw_rad)
        if scan is not None and (not drive or math.dist(now[:2], drive[-1][0][:2]) >= 0.25
                                 or abs(math.remainder(now[2] - drive[-1][0][2], math.tau)) >= 0.2):
            drive.append((now, scan))
    sim.watch(take)
    for room in ("CORRIDOR EST", "BUREAU 201"):
        runtime.move(room)
        runtime.run(max_time_s=300)
    return drive


def increment(before, after) -> tuple[float, float, float]:
    """Thrun's (rot1, trans, rot2) from one odometry pose to the next."""
    dx, dy = after[0] - before[0], after[1] - before[1]
    trans = math.hypot(dx, dy)
    rot1 = math.remainder(math.atan2(dy, dx) - before[2], math.tau) if trans > 0.01 else 0.0
    return rot1, trans, math.remainder(after[2] - before[2] - rot1, math.tau)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    grid = build_occupancy_grid(building)
    drive = record_drive(building, grid)
    config = AmclConfig(min_particles=2000, max_particles=2000)
    rng = np.random.default_rng(2)

    def ours(fused: bool, lost: bool):
        """One update a call along the drive; ``lost``: every update weighed by the drive's first
        scan while the odometry goes on (the filter lost, random injection every update)."""
        pf = ParticleFilter(grid, config=config, seed=1, fused=fused)
        pf.predict(*drive[0][0])
        pf.initialize(Pose2D(*drive[0][0]))
        step = iter(drive[1:])

        def update() -> None:
            odometry, scan = next(step)
            pf.predict(*odometry)
            pf.correct(drive[0][1] if lost else scan, force=True)
        return update

    def peer(lost: bool):
        pf = ParticleFilter(grid, config=config, seed=1)  # its field and particles, not its update
        pf.initialize(Pose2D(*drive[0][0]))
        pairs = iter(zip(drive, drive[1:]))

        def update() -> None:
            (before, _), (after, scan) = next(pairs)
            scan = drive[0][1] if lost else scan
            numpy_update(pf, rng, increment(before, after), scan.ranges_m[::6].copy(), scan.angles_rad[::6].copy())
        return update

    cases = {"peer: plain numpy, same model": peer, "bimnav, step by step (fused=False)": partial(ours, False),
             "bimnav ParticleFilter (one fused kernel)": partial(ours, True)}
    updates = len(drive) - 1
    for lost in (False, True):
        # a sample: the whole drive, update after update, on a fresh filter (made before the clock
        # starts), the cases taking turns; and the update right after the other cases' drives, its
        # caches cold (the numpy peer's arrays push the field out of them)
        rates: dict[str, list[float]] = {name: [] for name in cases}
        first: dict[str, list[float]] = {name: [] for name in cases}
        for _ in range(args.repeat):
            for name, case in cases.items():
                update = case(lost)
                started = time.perf_counter()
                update()
                first[name].append(time.perf_counter() - started)
                for _ in range(updates - 1):
                    update()
                rates[name].append((time.perf_counter() - started) / updates)
        what = ("lost: the drive's first scan at every update, random injection throughout" if lost else
                f"tracking: the {updates} updates of a recorded drive of the twin")
        print(f"\nOne full particle-filter update, 2000 particles, 60 beams, one core — {what}; "
              f"median of {args.repeat} drives")
        print(f"  {'case':<44} {'ms/update':>10} {'updates/s':>10} {'ratio':>7} {'first, cold':>12}")
        peer_median = statistics.median(rates["peer: plain numpy, same model"])
        for name in cases:
            median = statistics.median(rates[name])
            print(f"  {name:<44} {median * 1e3:10.3f} {1 / median:10.0f} {median / peer_median:7.3f} "
                  f"{statistics.median(first[name]) * 1e3:9.3f} ms")
    print("  goal: bimnav >= 2000 updates/s (tracking)")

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
