"""How the costs grow with the building: time against size, with the fitted exponent, and a log-log plot.

1. Synthetic campuses (bench_semantic.campus: corridor cells, four offices off each) up to 100,820
   rooms: the semantic map's build (goal ≤ 10 s at 100,000 rooms), the planner's precomputation, one
   route query between random offices (goal ≤ 5 ms at 100,000 rooms; peer: networkx.dijkstra_path on
   the same passages and weights), and a whole SBT from one room.
2. A site floor of 5 m rooms (15 cm walls, a 90 cm door in two walls of each) at 5 cm a cell,
   rasterized from its wall footprints (bimnav.grid.occupancy.rasterize) and searched corner to
   corner with bimnav.grid.astar, up to 10,000 × 10,000 cells (a 500 m site): goal ≤ 5 s and ≤ 1 GB
   peak resident memory at 10,000², each size measured in a fresh process (its own peak RSS).
3. One particle-filter update (60 beams, demo building) against the number of particles: the rate
   along bench_localization's recorded drive (a tracking filter's updates, in a row).

Each curve's exponent k is the least-squares slope of log(time) on log(size): time ~ size^k.
The plot is written to benchmarks/scale.png.

    python benchmarks/bench_scale.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOM_CELLS = 100  # 5 m rooms at 5 cm


def campus_curve(cells_per_side: list[int]) -> list[dict]:
    import networkx as nx

    from bench_semantic import campus
    from bimnav.semantic import RoomPlanner, build_semantic_map, shortest_b_tree

    rows = []
    for cells in cells_per_side:
        building = campus(cells)
        started = time.perf_counter()
        semantic_map = build_semantic_map(building)
        built = time.perf_counter()
        planner = RoomPlanner(semantic_map)
        offices = [s.id for s in building.spaces if s.id.startswith("O")]
        planner._bound(offices[-1], offices[0])  # landmarks and CSR arrays, made on first use
        prepared = time.perf_counter()
        digraph = nx.DiGraph()
        for edge_id, passage in planner.map.passages.items():
            digraph.add_edge(passage.tail, passage.head, weight=planner.passage_weight(edge_id))
        rng = np.random.default_rng(1)
        ours, peer = [], []
        for _ in range(21):
            a, b = (str(x) for x in rng.choice(offices, size=2, replace=False))
            t0 = time.perf_counter()
            route = planner.route(a, b)
            t1 = time.perf_counter()
            expected = nx.dijkstra_path_length(digraph, a, b)
            t2 = time.perf_counter()
            ours.append(t1 - t0)
            peer.append(t2 - t1)
            assert expected <= route.total_weight + 1e-9
        sbt = []
        for source in offices[:: max(1, len(offices) // 5)][:5]:
            t0 = time.perf_counter()
            shortest_b_tree(planner.map.graph, source)
            sbt.append(time.perf_counter() - t0)
        rows.append({"rooms": len(building.spaces), "passages": len(planner.map.passages),
                     "map_s": built - started, "prepare_s": prepared - built,
                     "route_s": statistics.median(ours), "peer_route_s": statistics.median(peer),
                     "sbt_s": statistics.median(sbt)})
        print(f"  {rows[-1]['rooms']:>8,} rooms {rows[-1]['passages']:>8,} passages  map {rows[-1]['map_s']:7.2f} s  "
              f"precompute {rows[-1]['prepare_s']:6.2f} s  route {rows[-1]['route_s'] * 1e3:7.3f} ms  "
              f"peer networkx.dijkstra_path {rows[-1]['peer_route_s'] * 1e3:8.3f} ms  "
              f"ratio {rows[-1]['route_s'] / rows[-1]['peer_route_s']:6.3f}  SBT {rows[-1]['sbt_s'] * 1e3:8.2f} ms",
              flush=True)
    return rows


def site_footprints(size_cells: int, resolution_m: float = 0.05):
    """Wall footprints of a square site of 5 m rooms, ``size_cells`` cells a side."""
    from shapely.geometry import box

    rng = np.random.default_rng(0)
    side_m = size_cells * resolution_m
    room_m, wall_m, door_m = ROOM_CELLS * resolution_m, 0.15, 0.9
    n = int(round(side_m / room_m))
    walls = []
    for i in range(n + 1):  # a wall line every 5 m each way, cut by one door per room side
        k = i * room_m
        for j in range(n):
            lo = j * room_m
            gap = lo + rng.uniform(0.5, room_m - door_m - 0.5)
            if 0 < i < n:
                walls += [box(lo, k - wall_m / 2, gap, k + wall_m / 2), box(gap + door_m, k - wall_m / 2, lo + room_m,
                                                                           k + wall_m / 2)]
                gap = lo + rng.uniform(0.5, room_m - door_m - 0.5)
                walls += [box(k - wall_m / 2, lo, k + wall_m / 2, gap), box(k - wall_m / 2, gap + door_m, k + wall_m / 2,
                                                                           lo + room_m)]
            else:  # the outer walls, unbroken
                walls += [box(lo, k - wall_m / 2, lo + room_m, k + wall_m / 2),
                          box(k - wall_m / 2, lo, k + wall_m / 2, lo + room_m)]
    return walls


def grid_case(size_cells: int) -> dict:
    """One size, in this process: rasterize, then A* corner to corner; the peak RSS after both."""
    from bimnav.grid import astar
    from bimnav.grid.frame import GridFrame
    from bimnav.grid.occupancy import rasterize

    astar(np.zeros((8, 8), bool), (0, 0), (7, 7))  # compiled before the clock starts
    walls = site_footprints(size_cells)
    res = 0.05
    frame = GridFrame(-res, -res, res, rows=size_cells + 2, cols=size_cells + 2)  # a cell beyond each outer wall
    t0 = time.perf_counter()
    blocked = rasterize(frame, walls, touching=True)
    t1 = time.perf_counter()
    start, goal = frame.to_cell(1.0, 1.0), frame.to_cell(size_cells * res - 1.0, size_cells * res - 1.0)
    path = astar(blocked, start, goal)
    t2 = time.perf_counter()
    return {"cells": size_cells, "raster_s": t1 - t0, "astar_s": t2 - t1, "path_cells": len(path.cells),
            "cost": path.cost, "peak_rss_mb": _peak_rss_mb()}


def _peak_rss_mb() -> float:
    """This process's peak resident memory: VmHWM (ru_maxrss would carry the parent's over exec)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def grid_curve(sizes: list[int]) -> list[dict]:
    rows = []
    for size in sizes:
        out = subprocess.run([sys.executable, __file__, "--grid-case", str(size)], capture_output=True, text=True,
                             check=True, env={**os.environ, "PYTHONPATH": _child_path()})
        row = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append(row)
        print(f"  {size:>6,}² cells  rasterize {row['raster_s']:6.2f} s  A* {row['astar_s']:6.2f} s  "
              f"total {row['raster_s'] + row['astar_s']:6.2f} s  peak RSS {row['peak_rss_mb']:7.0f} MB  "
              f"(path {row['path_cells']:,} cells, cost {row['cost']:.0f})", flush=True)
    return rows


def _child_path() -> str:
    """The grid cases' PYTHONPATH: the benchmarks, this checkout's sources (not whichever bimnav the
    interpreter has installed), then what the parent had."""
    parts = [str(HERE), str(HERE.parent / "src"), os.environ.get("PYTHONPATH", "")]
    return os.pathsep.join(p for p in parts if p)


def filter_curve(counts: list[int]) -> list[dict]:
    from bench_localization import record_drive
    from bimnav.geometry import Pose2D
    from bimnav.grid import build_occupancy_grid
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building
    from bimnav.localization import AmclConfig, ParticleFilter

    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    grid = build_occupancy_grid(building)
    drive = record_drive(building, grid)  # bench_localization's: a tracking filter's updates
    rows = []
    warm = ParticleFilter(grid, seed=1)  # numba's compilation (or its cache's load) before the clock
    warm.initialize(Pose2D(*drive[0][0]))
    for odometry, scan in drive[1:3]:
        warm.predict(*odometry)
        warm.correct(scan, force=True)
    for count in counts:
        pf = ParticleFilter(grid, config=AmclConfig(min_particles=count, max_particles=count), seed=1)
        pf.predict(*drive[0][0])
        pf.initialize(Pose2D(*drive[0][0]))
        started = time.perf_counter()
        for odometry, scan in drive[1:]:
            pf.predict(*odometry)
            pf.correct(scan, force=True)
        rows.append({"particles": count, "update_s": (time.perf_counter() - started) / (len(drive) - 1)})
        print(f"  {count:>7,} particles  update {rows[-1]['update_s'] * 1e3:7.3f} ms", flush=True)
    return rows


def exponent(sizes, times) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def plot(curves: dict[str, tuple[list[float], list[float], str]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for name, (sizes, times, unit) in curves.items():
        ax.loglog(sizes, times, "o-", label=f"{name} ({unit}): k = {exponent(sizes, times):.2f}")
    ax.set_xlabel("size (rooms, cells, particles)")
    ax.set_ylabel("median time (s)")
    ax.set_title("bimnav: time against size (log-log), time ~ size^k")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes only (a smoke run)")
    parser.add_argument("--grid-case", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.grid_case:
        print(json.dumps(grid_case(args.grid_case)))
        return
    campus_sizes = [10, 22] if args.quick else [10, 22, 45, 100, 142]
    grid_sizes = [500, 1000] if args.quick else [1000, 2000, 5000, 10000]
    particle_counts = [500, 2000] if args.quick else [500, 1000, 2000, 5000, 10000]

    print("\nScale: synthetic campus (corridor grid, four offices per corridor cell)")
    campus = campus_curve(campus_sizes)
    print("\nScale: site floor rasterized at 5 cm and searched corner to corner (fresh process per size)")
    grids = grid_curve(grid_sizes)
    print("\nScale: particle-filter update, 60 beams, against the number of particles")
    filters = filter_curve(particle_counts)

    rooms = [r["rooms"] for r in campus]
    cells = [r["cells"] ** 2 for r in grids]
    curves = {
        "semantic map build": (rooms, [r["map_s"] for r in campus], "rooms"),
        "SBT, whole campus": (rooms, [r["sbt_s"] for r in campus], "rooms"),
        "route query": (rooms, [r["route_s"] for r in campus], "rooms"),
        "rasterize": (cells, [r["raster_s"] for r in grids], "cells"),
        "A* corner to corner": (cells, [r["astar_s"] for r in grids], "cells"),
        "particle-filter update": ([r["particles"] for r in filters], [r["update_s"] for r in filters], "particles"),
    }
    print("\nFitted exponents (time ~ size^k)")
    for name, (sizes, times, unit) in curves.items():
        print(f"  {name:<28} k = {exponent(sizes, times):5.2f}  (over {unit} {sizes[0]:,} … {sizes[-1]:,})")
    big, grid = campus[-1], grids[-1]
    print(f"\nAt {big['rooms']:,} rooms: map built in {big['map_s']:.2f} s (goal <= 10 s), route "
          f"{big['route_s'] * 1e3:.3f} ms (goal <= 5 ms; ratio to networkx.dijkstra_path "
          f"{big['route_s'] / big['peer_route_s']:.3f}), precomputation {big['prepare_s']:.2f} s")
    print(f"At {grid['cells']:,}² cells: rasterize + A* {grid['raster_s'] + grid['astar_s']:.2f} s (goal <= 5 s), "
          f"peak RSS {grid['peak_rss_mb']:.0f} MB (goal <= 1024 MB)")
    target = HERE / "scale.png"
    plot(curves, target)
    print(f"(plot written to {target.relative_to(HERE.parent)})")
    if not math.isfinite(grid["astar_s"]):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
