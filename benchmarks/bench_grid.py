"""Grid planning speed, side by side with named peers in the same run.

1. Exact A* on a 2000×2000 building-like grid (rooms off corridors, walls three cells thick,
   door gaps), start and goal in opposite corner rooms, vs pyastar2d (C++; it prices a diagonal
   step as 1, so its paths are not the shortest). Goal: ours ≤ 1.0× pyastar2d's median.
2. The cascade between two far-apart rooms (demo building, Office_A) vs one global A* between
   the same points. Goal: the cascade ≥ 5× faster.

    python benchmarks/bench_grid.py [--repeat N]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pyastar2d

from _timing import compare, print_table
from bimnav.grid import astar, build_occupancy_grid
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation.cascade import PlanningGrid, plan_basic, plan_cascade
from bimnav.semantic import RoomPlanner, build_semantic_map

OFFICE_A = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"


def building_like_grid(size: int = 2000, room: int = 100, wall: int = 3, door: int = 18, seed: int = 0) -> np.ndarray:
    """Blocked cells of a floor of ``room``-cell rooms: every room wall has one door gap, and
    every fourth row of rooms is a corridor band with no walls across it."""
    rng = np.random.default_rng(seed)
    blocked = np.zeros((size, size), bool)
    for k in range(0, size + 1, room):
        blocked[max(0, k - wall // 2): k + wall - wall // 2, :] = True
        blocked[:, max(0, k - wall // 2): k + wall - wall // 2] = True
    n = size // room
    for i in range(n):
        for j in range(n):
            r0, c0 = i * room, j * room
            if i % 4 == 1:  # a corridor band: open to its neighbours left and right
                blocked[r0 + wall: r0 + room - wall, c0 - wall: c0 + wall] = False if j else blocked[
                    r0 + wall: r0 + room - wall, c0 - wall: c0 + wall]
            gap = int(rng.integers(wall + 2, room - door - wall - 2))
            blocked[r0 - wall: r0 + wall, c0 + gap: c0 + gap + door] = False  # a door in the south wall
            gap = int(rng.integers(wall + 2, room - door - wall - 2))
            blocked[r0 + gap: r0 + gap + door, c0 - wall: c0 + wall] = False  # and in the west wall
    blocked[:wall, :] = blocked[-wall:, :] = True
    blocked[:, :wall] = blocked[:, -wall:] = True
    return blocked


def far_rooms(planner: RoomPlanner) -> tuple[str, str]:
    """Two rooms of one storey joined by the longest route."""
    from bimnav.semantic import shortest_b_tree

    best = (0.0, None, None)
    nodes = list(planner.map.graph.nodes)
    for start in nodes[:: max(1, len(nodes) // 25)]:
        distance, _ = shortest_b_tree(planner.map.graph, start)
        goal = max(distance, key=distance.get)
        if distance[goal] > best[0]:
            best = (distance[goal], start, goal)
    return best[1], best[2]


def cascade_vs_global(name: str, building, repeat: int) -> None:
    planner = RoomPlanner(build_semantic_map(building))
    start, goal = far_rooms(planner)
    route = planner.route(start, goal)
    storey = building.space(start).storey
    planning = PlanningGrid.from_grid(build_occupancy_grid(building, storey))
    a, b = route.waypoints[0], route.waypoints[-1]
    medians = compare({
        "peer: one global A* between the same points": lambda: plan_basic(planning, (a.x, a.y), (b.x, b.y)),
        "bimnav cascade (room-windowed A* per passage)": lambda: plan_cascade(route, building, planning),
    }, repeat=repeat)
    print_table(f"{name}: {route.room_labels[0]} -> {route.room_labels[-1]} ({len(route.rooms)} rooms, "
                f"grid {planning.frame.rows}×{planning.frame.cols})", medians,
                "peer: one global A* between the same points", "bimnav ratio <= 0.2 (5x faster)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    blocked = building_like_grid()
    weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
    start, goal = (50, 50), (1950, 1950)
    ours = astar(blocked, start, goal)
    theirs = pyastar2d.astar_path(weights, start, goal, allow_diagonal=True)
    assert theirs is not None and len(ours.cells)
    print(f"\n(A* path {ours.cost:.1f} cells long, octile; pyastar2d's path has {len(theirs)} cells)")
    medians = compare({
        "peer: pyastar2d.astar_path (C++, diagonal step = 1)": lambda: pyastar2d.astar_path(
            weights, start, goal, allow_diagonal=True),
        "bimnav grid.astar (exact octile)": lambda: astar(blocked, start, goal),
    }, repeat=args.repeat)
    print_table("A* on a 2000×2000 building-like grid, corner room to corner room", medians,
                "peer: pyastar2d.astar_path (C++, diagonal step = 1)", "bimnav ratio <= 1.0")

    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        demo = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    cascade_vs_global("Demo building", demo, args.repeat)
    cascade_vs_global("Office_A", load_building(OFFICE_A), args.repeat)


if __name__ == "__main__":
    main()
