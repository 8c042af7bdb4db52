"""Landmark (ALT) bounds against networkx's exact distances: never above the distance to the target
(admissible), never dropping by more than a hyperedge's weight along one towards it (consistent on every
node that reaches the target), exact at a landmark."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from random_graphs import random_pair

from bimnav.semantic import Hypergraph
from bimnav.semantic.landmarks import Landmarks, combined


def _random(seed: int):
    return random_pair(seed, nodes=80, hyperedges=300, max_weight=4.0)


@pytest.mark.parametrize("seed", range(5))
def test_bounds_are_admissible_and_consistent(seed):
    H, G, rng = _random(seed)
    landmarks = Landmarks(H, lambda e: H.weight(e), k=6)
    to = {t: nx.single_source_dijkstra_path_length(G.reverse(copy=False), t) for t in range(0, 80, 7)}
    for target, distance in to.items():
        source = int(rng.integers(80))
        for h in (landmarks.potential(target), landmarks.potential(target, source, active=3)):
            for v in G:
                bound = h(v)
                assert bound >= 0.0
                if v in distance:
                    assert bound <= distance[v] + 1e-9, (target, v)
            for u, v, w in G.edges(data="weight"):
                if v in distance:  # (a node that cannot reach the target may be bounded anyhow: none is on a way there)
                    assert h(u) <= w + h(v) + 1e-9, (target, u, v)
        assert landmarks.potential(target)(target) == 0.0


def test_the_bound_from_a_landmark_to_it_is_its_exact_distance():
    H, G, _ = _random(11)
    landmarks = Landmarks(H, lambda e: H.weight(e), k=4)
    assert len(landmarks.landmarks) == landmarks.k == 4 and len(set(landmarks.landmarks)) == 4
    for target in landmarks.landmarks:
        h = landmarks.potential(target)
        exact = nx.single_source_dijkstra_path_length(G.reverse(copy=False), target)
        for v, d in exact.items():
            assert h(v) == pytest.approx(d, rel=1e-12)  # d(v, L) − d(L, L): the "to L" term is exact


def test_landmarks_are_chosen_far_apart():
    # a path 0 → 1 → … → 9 and back: the first landmark is node 0, the next the far end
    H = Hypergraph()
    for v in range(9):
        H.add_hyperedge([v], v + 1, 1.0)
        H.add_hyperedge([v + 1], v, 1.0)
    landmarks = Landmarks(H, np.ones(18), k=2)
    assert landmarks.landmarks == [0, 9]
    assert landmarks.potential(9)(0) == 9.0 and landmarks.potential(0)(5) == 5.0


def test_no_landmarks_on_an_empty_graph_and_none_with_multi_tail_hyperedges():
    empty = Landmarks(Hypergraph(), np.zeros(0))
    assert empty.landmarks == [] and empty.potential("x")("y") == 0.0
    H = Hypergraph()
    H.add_hyperedge(["a", "b"], "c")
    with pytest.raises(ValueError, match="single tail"):
        Landmarks(H, np.ones(1))


def test_combined_takes_the_largest_bound():
    h = combined([lambda v: v * 1.0, lambda v: 10.0 - v])
    assert [h(v) for v in (0, 4, 5, 10)] == [10.0, 6.0, 5.0, 10.0]
