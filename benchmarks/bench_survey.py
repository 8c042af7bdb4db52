"""Whole-floor survey planning: its time, and its tour against PyVRP's on the same poses and costs.

1. Planning the whole survey (viewpoints for every room, the travel costs between them, the tour),
   Office_A Level 1 and a synthetic 200-room floor. Goal: ≤ 1 s for the 200 rooms.
2. The tour alone, on each floor's viewpoints and cost matrix, against PyVRP (a hybrid genetic search,
   given `--peer-seconds`, 10 s by default, for the same open path from the start dock to the end dock).
   Goal: our tour's cost within 3 % of PyVRP's.
3. The survey split across 3 robots (Office_A Level 1, the docks `bimnav survey --robots 3` gives them),
   its makespan (the longest robot's route) against PyVRP's best: PyVRP minimises the summed distance,
   so its makespan is found by bisection on a limit on each route's distance (``max_distance``), each
   probe given `--peer-seconds`. Goal: ours within 5 % of PyVRP's; and the time the split takes.

    python benchmarks/bench_survey.py [--repeat N] [--peer-seconds S] [--robots K]

PyVRP is a peer of the benchmarks only (scripts/bench.sh installs it into build/bench-peers); without it
the tour's row says so and the rest runs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from shapely.geometry import box

from _timing import compare, print_table
from bimnav.building import Building, Door, LinkSource, Space, Storey, Wall
from bimnav.building.robot_spec import JACKAL
from bimnav.grid import RoomIndex, astar_on_costs, build_occupancy_grid, planning_costs
from bimnav.ifc import load_building
from bimnav.survey import plan_split_survey, plan_survey, solve_tour, split_tour, travel_costs, travel_grid
from bimnav.survey.plan import SurveyPlan

OFFICE_A = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"
STOREY = Storey("F", "Synthetic floor", 0.0)
ROOM_W, ROOM_D, CORRIDOR, WALL = 3.0, 4.0, 2.0, 0.2


def office_floor(rooms_per_side: int = 10, bands: int = 10) -> Building:
    """``bands`` corridors running east, each with ``rooms_per_side`` offices (3 × 4 m) north and south of
    it, a door from each office to its corridor, and a spine corridor along the west end joining the
    corridors: ``2 · rooms_per_side · bands`` offices (200 by default) and ``bands + 1`` corridors."""
    spaces, walls, doors = [], [], []
    band_h = 2 * ROOM_D + CORRIDOR
    length = rooms_per_side * ROOM_W
    height = bands * band_h
    spine = Space("spine", "S", "Spine", STOREY.id, box(-CORRIDOR, 0.0, 0.0, height).buffer(-WALL / 2))
    spaces.append(spine)
    walls.append(_wall("w-west", -CORRIDOR, 0.0, -CORRIDOR, height))
    walls.append(_wall("w-east", length, 0.0, length, height))
    for b in range(bands):
        y0 = b * band_h
        yc0, yc1 = y0 + ROOM_D, y0 + ROOM_D + CORRIDOR
        walls += [_wall(f"w{b}-s", 0.0, y0, length, y0), _wall(f"w{b}-cs", 0.0, yc0, length, yc0),
                  _wall(f"w{b}-cn", 0.0, yc1, length, yc1), _wall(f"w{b}-cw", 0.0, yc0, 0.0, yc1)]
        corridor = Space(f"c{b}", f"C{b}", f"Corridor {b}", STOREY.id, box(0.0, yc0, length, yc1).buffer(-WALL / 2))
        spaces.append(corridor)
        doors.append(_door(f"d{b}", (0.0, (yc0 + yc1) / 2), (1.0, 0.0), ("spine", corridor.id)))
        for side, (ry0, ry1, wall_y) in enumerate(((y0, yc0, yc0), (yc1, y0 + band_h, yc1))):
            for k in range(rooms_per_side):
                x0 = k * ROOM_W
                room = Space(f"r{b}-{side}-{k}", f"{b}{side}{k:02d}", f"Office {b}{side}{k:02d}", STOREY.id,
                             box(x0, ry0, x0 + ROOM_W, ry1).buffer(-WALL / 2))
                spaces.append(room)
                walls.append(_wall(f"w{b}-{side}-{k}", x0, ry0, x0, ry1))
                doors.append(_door(f"d{b}-{side}-{k}", (x0 + ROOM_W / 2, wall_y), (0.0, 1.0),
                                   (room.id, corridor.id)))
    walls += [_wall("w-s", -CORRIDOR, 0.0, 0.0, 0.0), _wall("w-n", -CORRIDOR, height, length, height)]
    return Building("synthetic floor", "IFC4", "-", (STOREY,), tuple(spaces), tuple(doors), tuple(walls))


def _wall(id_: str, x0: float, y0: float, x1: float, y1: float) -> Wall:
    return Wall(id_, id_, STOREY.id, box(x0, y0, x1, y1).buffer(WALL / 2, join_style="mitre"), 0.0, 3.0,
                ("Concrete",), False)


def _door(id_: str, centre: tuple[float, float], normal: tuple[float, float], spaces: tuple[str, str]) -> Door:
    cx, cy = centre
    half = 0.45
    footprint = box(cx - WALL / 2, cy - half, cx + WALL / 2, cy + half) if normal[0] else box(
        cx - half, cy - WALL / 2, cx + half, cy + WALL / 2)
    return Door(id_, id_, STOREY.id, centre, 0.9, 2.1, normal, "SINGLE_SWING_LEFT", spaces,
                LinkSource.SPACE_BOUNDARY, wall_thickness_m=WALL, footprint=footprint)


def floors() -> dict[str, tuple]:
    """``{name: (grid, rooms, start dock)}`` of the two floors measured."""
    office = load_building(OFFICE_A)
    grid = build_occupancy_grid(office, "Level 1")
    rooms = RoomIndex(grid.frame, [s for s in office.spaces if s.storey == grid.storey])
    synthetic = office_floor()
    sgrid = build_occupancy_grid(synthetic)
    return {"Office_A Level 1": (grid, rooms, rooms.spaces[0].id),
            "synthetic 200-room floor": (sgrid, RoomIndex(sgrid.frame, synthetic.spaces), "spine")}


def tour_matrix(grid, plan: SurveyPlan) -> np.ndarray:
    """The cost matrix of the plan's stops (start first, end last, both the dock): the tour's input."""
    cells = np.array([s.cell for s in plan.stops[:-1]], np.int64)
    return travel_costs(travel_grid(grid, JACKAL), cells)


def pyvrp_tour(costs: np.ndarray, seconds: float, scale: float = 1000.0) -> float | None:
    """PyVRP's best open path from node 0 back to node 0 through every other node (a round trip, as
    ``solve_tour`` is asked for), in ``seconds``; None when PyVRP is not installed."""
    try:
        from pyvrp import Model
        from pyvrp.stop import MaxRuntime
    except ImportError:
        return None
    model = Model()
    nodes = [model.add_location(x=0, y=0) for _ in range(len(costs))]  # where they are is in the edges
    depot = model.add_depot(nodes[0])
    model.add_vehicle_type(1, start_depot=depot, end_depot=depot)
    for node in nodes[1:]:
        model.add_client(node)
    units = np.rint(costs * scale).astype(np.int64)
    for a, frm in enumerate(nodes):
        for b, to in enumerate(nodes):
            if a != b:
                model.add_edge(frm, to, distance=int(units[a, b]))
    result = model.solve(stop=MaxRuntime(seconds), seed=0, display=False)
    return result.cost() / scale


def split_instance(robots: int) -> tuple[np.ndarray, int]:
    """Office_A Level 1's viewpoints and the docks of ``robots`` robots as ``bimnav survey --robots`` gives
    them: the cost matrix (the docks first) and how many docks."""
    from bimnav.app.services.survey import SurveyRequest
    from bimnav.app.services.survey_fleet import fleet_docks

    office = load_building(OFFICE_A)
    grid = build_occupancy_grid(office, "Level 1")
    rooms = RoomIndex(grid.frame, [s for s in office.spaces if s.storey == grid.storey])
    docks = fleet_docks(office, SurveyRequest(storey="Level 1"), robots)
    split = plan_split_survey(grid, rooms, docks=[d.id for d in docks])
    cells = [p.stops[0].cell for p in split.plans] + [s.cell for p in split.plans for s in p.stops[1:-1]]
    return travel_costs(travel_grid(grid, JACKAL), np.array(cells, np.int64)), robots


def pyvrp_makespan(costs: np.ndarray, robots: int, seconds: float, scale: float = 1000.0,
                   tolerance: float = 0.002) -> tuple[float, int] | None:
    """PyVRP's least makespan for ``robots`` robots, robot ``k`` from node ``k`` and back to it, through
    every other node: bisection on ``max_distance`` (a limit on each route), each probe a solve of
    ``seconds``; a probe that finds a solution within the limit lowers the upper end to its makespan. The
    range starts at the makespan of PyVRP's least summed distance and at the larger of two lower bounds
    (that sum shared evenly; the farthest viewpoint's round trip from its nearest dock). Returns the best
    makespan and the probes made; None when PyVRP is not installed."""
    try:
        from pyvrp import Model
        from pyvrp.stop import MaxRuntime
    except ImportError:
        return None
    units = np.rint(costs * scale).astype(np.int64)

    def solve(limit: int | None):
        model = Model()
        nodes = [model.add_location(x=0, y=0) for _ in range(len(costs))]
        for k in range(robots):
            depot = model.add_depot(nodes[k])
            model.add_vehicle_type(1, start_depot=depot, end_depot=depot,
                                   **({} if limit is None else {"max_distance": limit}))
        for node in nodes[robots:]:
            model.add_client(node)
        for a, frm in enumerate(nodes):
            for b, to in enumerate(nodes):
                if a != b:
                    model.add_edge(frm, to, distance=int(units[a, b]))
        result = model.solve(stop=MaxRuntime(seconds), seed=0, display=False)
        if not result.is_feasible():
            return None
        return result.cost(), max(route.distance() for route in result.best.routes())

    total, hi = solve(None)
    trips = (units[:robots, robots:] + units[robots:, :robots].T).min(axis=0)
    lo, probes = max(total / robots, float(trips.max())), 1
    while hi > lo * (1 + tolerance):
        probes += 1
        found = solve(int((lo + hi) / 2))
        if found is None:
            lo = (lo + hi) / 2
        else:
            hi = found[1]
    return hi / scale, probes


def pooling_error(grid, plan: SurveyPlan, pairs: int = 30, seed: int = 0) -> tuple[float, float]:
    """The median and largest relative difference between the pooled travel costs and A* on the grid's
    own cells (the planning costs at 5 cm), over random pairs of the plan's viewpoints."""
    fine = planning_costs(grid, radius_m=JACKAL.inscribed_radius_m)
    cells = np.array([s.cell for s in plan.stops[1:-1]], np.int64)
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(cells), (pairs, 2))
    pooled = travel_costs(travel_grid(grid, JACKAL), cells)
    errors = []
    for a, b in picked:
        if a == b or not np.isfinite(pooled[a, b]):
            continue
        exact = astar_on_costs(fine, tuple(cells[a]), tuple(cells[b]), min_cost=1.0).cost * grid.frame.resolution_m
        errors.append(abs(pooled[a, b] - exact) / exact)
    return float(np.median(errors)), float(np.max(errors))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--peer-seconds", type=float, default=10.0)
    parser.add_argument("--robots", type=int, default=3)
    args = parser.parse_args()
    split_row(args)
    for name, (grid, rooms, dock) in floors().items():
        plan = plan_survey(grid, rooms, start=dock)  # compiles the kernels, warms the caches
        case = "plan_survey (viewpoints + costs + tour)"
        medians = compare({case: lambda grid=grid, rooms=rooms, dock=dock: plan_survey(grid, rooms, start=dock)},
                          repeat=args.repeat)
        cpu = time.process_time()
        for _ in range(args.repeat):
            plan_survey(grid, rooms, start=dock)
        cpu_s = (time.process_time() - cpu) / args.repeat
        short = [r.label for r in plan.short]
        print_table(f"{name}: {len(rooms.spaces)} rooms, {len(plan.stops) - 2} viewpoints, "
                    f"{len(plan.unreachable)} rooms unreachable, {len(short)} short of their target",
                    medians, case, "≤ 1 s for 200 rooms")
        print(f"  the same, processor time of this process: {cpu_s:.3f} s a plan (the machine's load aside)")
        median_error, worst_error = pooling_error(grid, plan)
        print(f"  travel costs on the pooled grid against A* on the grid's own cells: {median_error:.1%} apart "
              f"(median of 30 pairs), {worst_error:.1%} at most")
        costs = tour_matrix(grid, plan)
        start = time.perf_counter()
        ours = solve_tour(costs, 0, 0).cost
        ours_s = time.perf_counter() - start
        peer = pyvrp_tour(costs, args.peer_seconds)
        if peer is None:
            print(f"  tour: ours {ours:.2f} in {ours_s:.3f} s; PyVRP is not installed (scripts/bench.sh installs it)")
        else:
            print(f"  tour: ours {ours:.2f} in {ours_s:.3f} s, PyVRP {peer:.2f} in {args.peer_seconds:g} s, "
                  f"ratio {ours / peer:.4f} (goal ≤ 1.03)")



def split_row(args) -> None:
    costs, robots = split_instance(args.robots)
    docks = [(k, k) for k in range(robots)]
    ours = split_tour(costs, docks)  # compiles the kernels
    medians = compare({"split_tour": lambda: split_tour(costs, docks)}, repeat=args.repeat)
    cpu = time.process_time()
    for _ in range(args.repeat):
        split_tour(costs, docks)
    cpu_s = (time.process_time() - cpu) / args.repeat
    alone = solve_tour(costs[np.ix_(np.r_[0, robots:len(costs)], np.r_[0, robots:len(costs)])], 0, 0).cost
    print_table(f"Office_A Level 1 split across {robots} robots: {len(costs) - robots} viewpoints", medians,
                "split_tour", "reported")
    print(f"  the same, processor time of this process: {cpu_s:.3f} s a split (the machine's load aside)")
    print(f"  makespan {ours.makespan:.2f} (routes {', '.join(f'{c:.2f}' for c in ours.costs)}); one robot's "
          f"tour from the first dock {alone:.2f}: {ours.makespan / alone:.3f} of it")
    peer = pyvrp_makespan(costs, robots, args.peer_seconds)
    if peer is None:
        print("  PyVRP is not installed (scripts/bench.sh installs it)")
    else:
        print(f"  PyVRP's makespan {peer[0]:.2f} after {peer[1]} probes of {args.peer_seconds:g} s; ratio "
              f"{ours.makespan / peer[0]:.4f} (goal ≤ 1.05)")


if __name__ == "__main__":
    main()
