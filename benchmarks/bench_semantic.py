"""Room planner speed, side by side with named peers in the same run.

1. SBT on a 2,000-node, 10,000-hyperedge hypergraph with multi-tail hyperedges vs halp's
   shortest_b_tree (Gallo's SBT in pure Python). Goal: ratio ≤ 0.05 (≥ 20× faster).
2. SBT on a 20,000-node, 100,000-hyperedge single-tail hypergraph vs networkx.single_source_dijkstra
   on the equivalent digraph. Goal: ratio ≤ 0.25. The CSR arrays' build (once per structural change,
   not per query) is its own row; the pure-Python reference is shown beside.
3. One route query on a 10,125-room building-like map (already built): a grid of corridor cells,
   four offices off each. Peer: networkx.dijkstra_path on the same passages and weights. Goal:
   ≤ 0.25 ms; the precomputation (map, landmarks, CSR) is printed beside it.
3. A live change and re-plan on Office_A (flag the middle room of a route as a hazard, plan again).
   Peer: rebuilding the semantic map from the Building and planning. Goal: ≤ 5 ms.

    python benchmarks/bench_semantic.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import networkx as nx
import numpy as np
from shapely.geometry import box

from _timing import compare, print_table
from bimnav.building import Building, Door, LinkSource, Space, Storey
from bimnav.ifc import load_building
from bimnav.semantic import Hypergraph, RoomPlanner, build_semantic_map, shortest_b_tree
from bimnav.semantic.csr import build_csr
from bimnav.semantic.sbt import reference_shortest_b_tree

OFFICE_A = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"


def random_hypergraph(n: int, m: int, seed: int = 0) -> tuple[Hypergraph, nx.DiGraph]:
    rng = np.random.default_rng(seed)
    tails = rng.integers(n, size=m)
    heads = (tails + rng.integers(1, n, size=m)) % n
    weights = rng.random(m)
    H, G = Hypergraph(), nx.DiGraph()
    for v in range(n):
        H.add_node(v)
    G.add_nodes_from(range(n))
    for a, b, w in zip(tails.tolist(), heads.tolist(), weights.tolist()):
        H.add_hyperedge([a], b, w)
        if not G.has_edge(a, b) or G[a][b]["weight"] > w:
            G.add_edge(a, b, weight=w)
    return H, G


def random_multi_tail_hypergraph(n: int, m: int, seed: int = 0):
    """Hyperedges with 1, 2 or 3 tails (half, 30 %, 20 %), random heads and weights; ours and halp's."""
    from halp.directed_hypergraph import DirectedHypergraph  # the peer: scripts/bench.sh installs it

    rng = np.random.default_rng(seed)
    H, peer = Hypergraph(), DirectedHypergraph()
    for v in range(n):
        H.add_node(v)
        peer.add_node(v)
    for _ in range(m):
        k = int(rng.choice([1, 2, 3], p=[0.5, 0.3, 0.2]))
        nodes = rng.choice(n, size=k + 1, replace=False).tolist()
        w = float(rng.random())
        H.add_hyperedge(nodes[:-1], nodes[-1], w)
        peer.add_hyperedge(set(nodes[:-1]), {nodes[-1]}, weight=w)
    return H, peer


def campus(cells: int = 45, spacing_m: float = 12.0) -> Building:
    """A building-like floor: a cells × cells grid of corridor spaces, each with four offices off it."""
    storey = Storey("S0", "Level 0", 0.0)
    spaces, doors = [], []

    def door(name, centre, normal, a, b):
        doors.append(Door(f"D{len(doors)}", name, "S0", centre, 1.0, 2.1, normal, "SINGLE_SWING_LEFT", (a, b),
                          LinkSource.GEOMETRY, swing_space=b))

    half = 2.0  # corridor cells are 4 m squares, offices 3 m squares beside them
    for i in range(cells):
        for j in range(cells):
            x, y = i * spacing_m, j * spacing_m
            cid = f"C{i}_{j}"
            spaces.append(Space(cid, cid, f"Corridor {i}-{j}", "S0", box(x - half, y - half, x + half, y + half)))
            if i:
                door(f"{cid}-W", (x - spacing_m / 2, y), (1.0, 0.0), f"C{i - 1}_{j}", cid)
            if j:
                door(f"{cid}-S", (x, y - spacing_m / 2), (0.0, 1.0), f"C{i}_{j - 1}", cid)
            for k, (dx, dy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
                oid = f"O{i}_{j}_{k}"
                ox, oy = x + dx * 3.5, y + dy * 3.5
                spaces.append(Space(oid, oid, f"Office {i}-{j}-{k}", "S0", box(ox - 1.5, oy - 1.5, ox + 1.5, oy + 1.5)))
                door(f"{oid}-door", (x + dx * half, oy), (float(dx), 0.0), cid, oid)
    return Building("campus", "synthetic", "-", (storey,), tuple(spaces), tuple(doors), ())


def main() -> None:
    from halp.algorithms.directed_paths import shortest_b_tree as halp_shortest_b_tree

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    H, peer = random_multi_tail_hypergraph(2_000, 10_000)
    source = max(H.nodes, key=lambda v: len(H.out_edges(v)))  # one that reaches nearly all
    ours, (_, halp_distance) = shortest_b_tree(H, source), halp_shortest_b_tree(peer, source)
    # the same nodes reached; halp's labels are never lower than ours (ours are the least fixed
    # point, as tests/semantic/test_sbt.py checks; halp's can settle a head too early and be higher)
    assert sum(np.isfinite(list(halp_distance.values()))) == len(ours[0])
    assert all(ours[0][v] <= halp_distance[v] + 1e-9 for v in ours[0])
    higher = sum(halp_distance[v] > ours[0][v] + 1e-9 for v in ours[0])
    medians = compare({
        "peer: halp shortest_b_tree": lambda: halp_shortest_b_tree(peer, source),
        "bimnav shortest_b_tree (compiled)": lambda: shortest_b_tree(H, source),
        "bimnav reference_shortest_b_tree (pure Python)": lambda: reference_shortest_b_tree(H, source),
        "bimnav CSR build (once per structural change)": lambda: build_csr(H),
    }, repeat=args.repeat)
    print_table(f"SBT, 2,000 nodes / 10,000 hyperedges with 1-3 tails ({len(ours[0]):,} reached; "
                f"halp's label higher than the least fixed point on {higher})", medians,
                "peer: halp shortest_b_tree", "bimnav compiled ratio <= 0.05 (>= 20x halp)")

    H, G = random_hypergraph(20_000, 100_000)
    medians = compare({
        "peer: networkx.single_source_dijkstra": lambda: nx.single_source_dijkstra(G, 0),
        "bimnav shortest_b_tree (compiled)": lambda: shortest_b_tree(H, 0),
        "bimnav reference_shortest_b_tree (pure Python)": lambda: reference_shortest_b_tree(H, 0),
        "bimnav CSR build (once per structural change)": lambda: build_csr(H),
    }, repeat=args.repeat)
    print_table("SBT, 20,000 nodes / 100,000 single-tail hyperedges", medians,
                "peer: networkx.single_source_dijkstra", "bimnav compiled ratio <= 0.25")

    building = campus()
    started = time.perf_counter()
    semantic_map = build_semantic_map(building)
    built = time.perf_counter()
    planner = RoomPlanner(semantic_map)
    priced = time.perf_counter()
    planner._bound(building.spaces[-1].id, building.spaces[0].id)  # landmarks and CSR arrays, on first use
    bounded = time.perf_counter()
    precomputation = {"  precomputation: semantic map (once)": built - started,
                      "  precomputation: planner prices, route steps (once)": priced - built,
                      "  precomputation: landmarks (ALT) + CSR (once, first query)": bounded - priced}
    digraph = nx.DiGraph()
    for edge_id, passage in planner.map.passages.items():
        digraph.add_edge(passage.tail, passage.head, weight=planner.passage_weight(edge_id))
    offices = [s.id for s in building.spaces if s.id.startswith("O")]
    rng = np.random.default_rng(1)
    pairs = [tuple(rng.choice(offices, size=2, replace=False)) for _ in range(60)]
    ours, peer, read = [], [], []
    for a, b in pairs:  # each pair three times, ours and the peer's interleaved: the median per pair
        times: tuple[list[float], list[float], list[float]] = ([], [], [])
        for _ in range(3):
            started = time.perf_counter()
            route = planner.route(a, b)
            times[0].append(time.perf_counter() - started)
            started = time.perf_counter()
            nx.dijkstra_path(digraph, a, b)
            times[1].append(time.perf_counter() - started)
            nx.dijkstra_path(digraph, b, a)  # caches as cold again
            started = time.perf_counter()
            _ = planner.route(a, b).waypoints  # a route's waypoints are made when first read
            times[2].append(time.perf_counter() - started)
        ours.append(statistics.median(times[0]))
        peer.append(statistics.median(times[1]))
        read.append(statistics.median(times[2]))
        expected = nx.dijkstra_path_length(digraph, a, b)
        assert expected <= route.total_weight + 1e-9
    print_table(f"One route query, {len(building.spaces):,}-room campus ({len(planner.map.passages):,} passages), "
                f"{len(pairs)} random office pairs (median over pairs of each pair's median of 3); the "
                "precomputation the query relies on, once, beside it",
                {"peer: networkx.dijkstra_path": statistics.median(peer),
                 "bimnav RoomPlanner.route": statistics.median(ours),
                 "  ... and its waypoints read": statistics.median(read), **precomputation},
                "peer: networkx.dijkstra_path", "bimnav median <= 0.00025 s")
    print(f"  queries before the precomputation pays for itself against the peer: "
          f"{sum(precomputation.values()) / max(statistics.median(peer) - statistics.median(ours), 1e-12):.0f} "
          "(all of it), "
          f"{(bounded - priced) / max(statistics.median(peer) - statistics.median(ours), 1e-12):.0f} (the landmarks)")

    office = load_building(OFFICE_A)
    office_planner = RoomPlanner(build_semantic_map(office))
    start = max(office_planner.map.graph.nodes, key=lambda v: len(office_planner.map.graph.out_edges(v)))
    reach, _ = shortest_b_tree(office_planner.map.graph, start)
    goal = max(reach, key=reach.get)  # the far end of the building from its best-connected room
    base = office_planner.route(start, goal)
    middle = base.rooms[len(base.rooms) // 2]
    flagged = [False]

    def live_change_and_replan():
        flagged[0] = not flagged[0]
        office_planner.set_hazard(middle, flagged[0])
        return office_planner.route(start, goal)

    def rebuild_and_replan():
        fresh = RoomPlanner(build_semantic_map(office))
        fresh.set_hazard(middle)
        return fresh.route(start, goal)

    medians = compare({"peer: rebuild the semantic map, then plan": rebuild_and_replan,
                       "bimnav set_hazard + route (live)": live_change_and_replan}, repeat=max(args.repeat, 21))
    print_table(f"Live change + re-plan on Office_A ({len(base.rooms)}-room route)", medians,
                "peer: rebuild the semantic map, then plan", "bimnav median <= 0.005 s")


if __name__ == "__main__":
    main()
