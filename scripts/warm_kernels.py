"""Compile numba's kernels into their on-disk caches once, before the test workers start
(scripts/test.sh runs this beside mypy). On a fresh checkout each test worker, and each of the
first command-line runs the tests start in subprocesses, would otherwise compile the same kernels
at the same time, some 30 s of processor time each.

    .venv/bin/python scripts/warm_kernels.py            all of them
    .venv/bin/python scripts/warm_kernels.py missions   those a mission runs (the bridge, the simulator, ...)
    .venv/bin/python scripts/warm_kernels.py rest       the others (SBT, jump point search, the UWB fit, ...)

scripts/test.sh runs the two halves at once, beside mypy: some 20 s of compiling each on a fresh checkout.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bimnav.app.services.simulate import SimulationRequest, simulate
from bimnav.geometry.messages import LaserScan
from bimnav.grid import GridFrame, astar, build_occupancy_grid, mark_seen, simplify_path
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.localization import ParticleFilter
from bimnav.navigation import Localization, Mode, rough_position
from bimnav.semantic import Hypergraph, b_tree_edges, shortest_b_tree
from bimnav.survey import split_tour
from bimnav.uwb import fit_all


def main(part: str = "all") -> None:
    started = time.perf_counter()
    if part in ("all", "missions"):
        missions()
    if part in ("all", "rest"):
        rest()
    print(f"numba's kernels ({part}) compiled or loaded in {time.perf_counter() - started:.0f} s")


def missions() -> None:
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
        as_built = load_building(write_demo_building(Path(folder) / "as-built.ifc", as_built=True))
    # the particle filter's step-by-step reference path and its uniform cloud (the missions run the
    # fused update from a known start)
    step_by_step = ParticleFilter(build_occupancy_grid(building), fused=False)
    step_by_step.initialize_global(500)
    angles = np.linspace(-np.pi, np.pi, 60, endpoint=False)
    step_by_step.correct(LaserScan(0.0, angles, np.full(60, 3.0), 0.1, 30.0), force=True)
    # a mission on the bridge (sim, the cascade's planners, the follower, coverage, the filter) and
    # one in the basic mode on the truth, in the as-built world (findings)
    simulate(building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR NORD", max_time_s=20.0))
    simulate(building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR NORD", mode=Mode.BASIC, max_time_s=20.0,
                                         localization=Localization.TRUTH, world=as_built))


def rest() -> None:
    """What the missions do not reach: a whole SBT, jump point search on a uniform grid, the path's
    shortcuts, coverage without rooms, a UWB fit (Trust Region Reflective), the survey's coarse search and
    its split across robots."""
    graph = Hypergraph()
    graph.add_hyperedge({"a"}, "b", weight=1.0)
    graph.add_hyperedge({"a", "b"}, "c", weight=2.0)
    b_tree_edges(graph, shortest_b_tree(graph, "a")[1], "c")
    free = np.zeros((40, 40), bool)
    free[10:30, 20] = True
    simplify_path(free, astar(free, (0, 0), (39, 39)))
    mark_seen(np.zeros((40, 40), bool), ~free, GridFrame(0.0, 0.0, 0.05, rows=40, cols=40), 0.5, 0.5,
              np.linspace(-np.pi, np.pi, 36), np.full(36, 1.5), 30.0)
    turn = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    tags = np.column_stack([3 + 2 * np.cos(turn), 1 + (1.5 + np.sin(5 * turn)) * np.sin(turn), np.full(40, 0.3)])
    ranges = np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1) + 0.2
    fit_all(tags, ranges, anchor_z=1.2, bias_m=None)
    rough_position(tags, ranges, anchor_z=1.2, candidates=tags[:, :2].copy())
    points = np.random.default_rng(0).uniform(0.0, 10.0, (12, 2))
    split_tour(np.linalg.norm(points[:, None] - points[None], axis=2), [(0, 0), (1, 1)], iterations=5)


if __name__ == "__main__":
    if len(sys.argv) > 2 or (len(sys.argv) == 2 and sys.argv[1] not in ("all", "missions", "rest")):
        sys.exit("usage: warm_kernels.py [all|missions|rest]")
    main(*sys.argv[1:])
