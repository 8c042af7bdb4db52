"""The planner's compiled query (route_search, route_sums) called directly, against networkx's Dijkstra
on the same digraph and against plain sums, over random single-tail hypergraphs, guided and unguided,
on work arrays kept from one query to the next."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from random_graphs import random_pair

from bimnav.semantic import Hypergraph
from bimnav.semantic import _route_kernel as kernel
from bimnav.semantic.landmarks import Landmarks


def _random(seed: int):
    return random_pair(seed, nodes=120, hyperedges=420, max_weight=5.0)


class Query:
    """route_search's arguments but the source, target and count_start, its work arrays kept."""

    def __init__(self, H: Hypergraph, guided: bool, rng: np.random.Generator):
        csr = H.csr()
        m, n = len(csr.head), len(csr.nodes)
        out_ptr, out_edges = csr.live_out()
        landmarks = Landmarks(H, csr.weight.copy())
        vectors = landmarks.vectors if guided else np.zeros((n, 0))
        state = np.zeros((n, 4))
        state[:, kernel.STAMP] = -1.0
        pushes = m + int(np.diff(csr.in_ptr).max(initial=0)) + 1
        self.fixed = np.ascontiguousarray(np.column_stack((csr.weight, rng.random((m, 3)))))
        self.gaps = rng.random((m, 4))
        self.gap_count = rng.integers(3, 5, m).astype(np.int64)
        self.start_share = rng.random((n, 2))
        self.args = (out_ptr, out_edges, csr.in_ptr, csr.in_edges, csr.first_tail, csr.head, csr.weight,
                     vectors, landmarks.k if guided else 0, 6)
        self.work = (state, np.empty(pushes), np.empty(pushes, np.int64), np.zeros(1, np.int64),
                     self.fixed, self.gaps, self.gap_count, self.start_share)
        self.index = csr.index

    def __call__(self, source, target, count_start=True):
        return kernel.route_search(*self.args, self.index[source], self.index[target], *self.work, count_start)


@pytest.mark.parametrize("guided", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_route_search_finds_networkx_s_shortest_path(seed, guided):
    H, G, rng = _random(seed)
    query = Query(H, guided, rng)
    lengths = dict(nx.all_pairs_dijkstra_path_length(G))
    reached = unreached = 0
    for _ in range(150):
        a, b = (int(x) for x in rng.choice(len(G), 2, replace=False))
        found = query(a, b)
        edges, sums = found[0], found[1:]
        if b not in lengths[a]:
            assert len(edges) == 0 and math.isnan(sums[4])
            unreached += 1
            continue
        chain = [H.edge(e) for e in edges.tolist()]
        assert [next(iter(e.tail)) for e in chain] == [a] + [e.head for e in chain[:-1]] and chain[-1].head == b
        assert sum(e.weight for e in chain) == pytest.approx(lengths[a][b], rel=1e-12)
        assert sums[0] == pytest.approx(sum(query.fixed[e, 0] for e in edges), rel=1e-12)  # no start share
        reached += 1
    assert reached > 100  # most pairs are joined: the comparison ran


def test_route_sums_are_the_start_share_plus_each_passage_s_terms_and_gaps():
    rng = np.random.default_rng(3)
    m = 50
    fixed, gaps = rng.random((m, 4)), rng.random((m, 4))
    gap_count = rng.integers(3, 5, m).astype(np.int64)
    for _ in range(20):
        edges = rng.choice(m, int(rng.integers(0, 12))).astype(np.int64)
        start = rng.random(4)
        got = kernel.route_sums(edges, fixed, gaps, gap_count, *start.tolist())
        expected = [start[j] + sum(fixed[e, j] for e in edges) for j in range(4)]
        length = sum(gaps[e, j] for e in edges for j in range(gap_count[e]))
        assert got[:4] == pytest.approx(expected, rel=1e-12) and got[4] == pytest.approx(length, rel=1e-12, abs=0)


def test_kept_work_arrays_give_each_query_the_answer_of_fresh_ones():
    H, _, rng = _random(7)
    kept = Query(H, True, np.random.default_rng(0))
    pairs = [tuple(int(x) for x in rng.choice(120, 2, replace=False)) for _ in range(60)]
    for a, b in pairs:
        fresh = Query(H, True, np.random.default_rng(0))
        x, y = kept(a, b), fresh(a, b)
        assert np.array_equal(x[0], y[0]) and np.allclose(x[1:], y[1:], equal_nan=True)
    assert kept.work[3][0] == len(pairs)  # one stamp a query: nothing cleared in between


def test_the_start_room_s_share_counts_only_when_asked():
    H, _, rng = _random(2)
    query = Query(H, False, rng)
    a, b = 0, next(v for v in range(1, 120) if not math.isnan(query(0, v)[5]))
    with_start, without = query(a, b, True), query(a, b, False)
    assert np.array_equal(with_start[0], without[0])
    assert with_start[3] - without[3] == pytest.approx(query.start_share[query.index[a], 0])
    assert with_start[4] - without[4] == pytest.approx(query.start_share[query.index[a], 1])
    assert with_start[1] == without[1]  # distance and door terms have no start share
