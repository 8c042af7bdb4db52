"""shortest_b_tree against independent oracles: networkx Dijkstra, and a brute-force fixed point."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from bimnav.semantic import Hypergraph, b_tree_edges, shortest_b_tree


def _random_single_tail(rng, n, m):
    H, G = Hypergraph(), nx.MultiDiGraph()
    for v in range(n):
        H.add_node(v)
        G.add_node(v)
    for _ in range(m):
        u, v = rng.choice(n, size=2, replace=False)
        w = float(rng.integers(0, 20)) if rng.random() < 0.3 else float(rng.random() * 10)
        H.add_hyperedge([int(u)], int(v), w)
        G.add_edge(int(u), int(v), weight=w)
    return H, G


def test_equals_networkx_dijkstra_on_200_single_tail_hypergraphs():
    rng = np.random.default_rng(1993)
    for trial in range(200):
        n = int(rng.integers(2, 40))
        H, G = _random_single_tail(rng, n, int(rng.integers(1, 4 * n)))
        source = int(rng.integers(n))
        distance, predecessor = shortest_b_tree(H, source)
        expected = nx.single_source_dijkstra_path_length(G, source)
        assert distance.keys() == expected.keys(), trial
        for v, d in expected.items():
            assert distance[v] == pytest.approx(d, abs=1e-9)
            if v != source:
                edge = H.edge(predecessor[v])
                assert edge.head == v
                assert distance[v] == pytest.approx(edge.weight + sum(distance[t] for t in edge.tail))


def _fixed_point(H, source):
    """Least fixed point of d(v) = min_e w(e) + Σ d(tail(e)), by repeated relaxation."""
    d = {source: 0.0}
    changed = True
    while changed:
        changed = False
        for _, edge in H.edges():
            if edge.tail <= d.keys():
                label = edge.weight + sum(d[t] for t in edge.tail)
                if label < d.get(edge.head, math.inf) - 1e-12:
                    d[edge.head] = label
                    changed = True
    return d


def test_equals_a_brute_force_fixed_point_with_up_to_three_tails():
    rng = np.random.default_rng(42)
    for trial in range(300):
        n = int(rng.integers(3, 25))
        H = Hypergraph()
        for v in range(n):
            H.add_node(v)
        for _ in range(int(rng.integers(1, 5 * n))):
            k = int(rng.integers(1, 4))
            nodes = rng.choice(n, size=min(k + 1, n), replace=False)
            H.add_hyperedge([int(x) for x in nodes[:-1]], int(nodes[-1]), float(rng.random() * 5))
        source = int(rng.integers(n))
        distance, predecessor = shortest_b_tree(H, source)
        expected = _fixed_point(H, source)
        assert distance.keys() == expected.keys(), trial
        for v, d in expected.items():
            assert distance[v] == pytest.approx(d, abs=1e-9), trial
        for v in distance:  # the B-tree to v holds exactly the edges whose weights make up d(v)
            edges = b_tree_edges(H, predecessor, v)
            heads = [H.edge(e).head for e in edges]
            assert len(heads) == len(set(heads))
            reached = {source}
            for e in edges:  # tails before heads
                assert H.edge(e).tail <= reached
                reached.add(H.edge(e).head)


def test_a_hyperedge_waits_for_all_its_tails():
    H = Hypergraph()
    H.add_hyperedge(["s"], "a", 1.0)
    H.add_hyperedge(["a", "x"], "t", 0.0)  # x is never reached
    distance, _ = shortest_b_tree(H, "s")
    assert "t" not in distance and distance["a"] == 1.0


def test_target_stops_early_and_potential_keeps_the_answer():
    rng = np.random.default_rng(7)
    coords = rng.random((300, 2)) * 100
    H = Hypergraph()
    for i in range(300):
        for j in np.argsort(np.linalg.norm(coords - coords[i], axis=1))[1:6]:
            H.add_hyperedge([i], int(j), float(np.linalg.norm(coords[i] - coords[j])) * 1.1)
    full, _ = shortest_b_tree(H, 0)
    for target in (5, 77, 299):
        if target not in full:
            continue
        guided, pred = shortest_b_tree(H, 0, target=target,
                                       potential=lambda v, t=target: float(np.linalg.norm(coords[v] - coords[t])))
        assert guided[target] == pytest.approx(full[target])
        assert len(guided) < len(full)


def test_weight_override_and_unusable_edges():
    H = Hypergraph()
    a = H.add_hyperedge(["s"], "t", 1.0)
    H.add_hyperedge(["s"], "m", 1.0)
    H.add_hyperedge(["m"], "t", 1.0)
    assert shortest_b_tree(H, "s")[0]["t"] == 1.0
    assert shortest_b_tree(H, "s", weight=lambda e: None if e == a else H.edge(e).weight)[0]["t"] == 2.0
    H.set_weight(a, math.inf)
    assert shortest_b_tree(H, "s")[0]["t"] == 2.0


def test_bad_input_is_refused_with_the_value_named():
    H = Hypergraph()
    with pytest.raises(ValueError, match="non-negative"):
        H.add_hyperedge(["a"], "b", -1.0)
    with pytest.raises(ValueError, match="also in its tail"):
        H.add_hyperedge(["a"], "a")
    with pytest.raises(KeyError, match="'nowhere'"):
        shortest_b_tree(H, "nowhere")
    H.add_hyperedge(["a", "b"], "c")
    with pytest.raises(ValueError, match="single tail"):
        shortest_b_tree(H, "a", potential=lambda v: 0.0)


def test_dead_ends_are_skipped_when_searching_for_one_target():
    H = Hypergraph()
    for i in range(10):  # a corridor of 10 cells, each with an office off it
        if i:
            H.add_hyperedge([f"c{i - 1}"], f"c{i}", 1.0)
            H.add_hyperedge([f"c{i}"], f"c{i - 1}", 1.0)
        H.add_hyperedge([f"c{i}"], f"o{i}", 0.5)
        H.add_hyperedge([f"o{i}"], f"c{i}", 0.5)
    full, _ = shortest_b_tree(H, "o0")
    targeted, predecessor = shortest_b_tree(H, "o0", target="o9")
    assert targeted["o9"] == full["o9"] == 10.0
    assert not any(v.startswith("o") for v in targeted if v not in ("o0", "o9"))
    assert [H.edge(e).head for e in b_tree_edges(H, predecessor, "o9")] == [f"c{i}" for i in range(10)] + ["o9"]
