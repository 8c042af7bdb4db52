"""The compiled kernels: beams on a known room, and the graph through the gates against A* on any grid."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import csgraph

from bimnav.grid import _kernels as grid_kernels
from bimnav.survey import _kernels


def test_four_beams_see_the_row_and_column_of_their_cell_up_to_the_walls():
    blocked = np.ones((9, 11), bool)
    blocked[1:8, 1:10] = False
    local = np.full(blocked.shape, -1, np.int32)
    local[~blocked] = np.arange((~blocked).sum())
    angles = np.array([0.0, math.pi / 2, math.pi, 3 * math.pi / 2])
    seen = _kernels.beams_visibility(blocked, local, 0, 0, np.array([3]), np.array([4]), angles, 100.0)[0]
    marked = np.zeros(blocked.shape, bool)
    marked[local >= 0] = seen[local[local >= 0]]
    expected = np.zeros(blocked.shape, bool)
    expected[3, 1:10] = expected[1:8, 4] = True
    assert (marked == expected).all()
    short = _kernels.beams_visibility(blocked, local, 0, 0, np.array([3]), np.array([4]), angles[:1], 2.0)[0]
    assert sorted(np.argwhere(np.isin(local, np.nonzero(short)[0]))[:, 1].tolist()) == [4, 5, 6]


@pytest.mark.parametrize("seed", range(4))
def test_least_costs_through_any_gates_are_those_of_a_star(seed):
    rng = np.random.default_rng(seed)
    cost = rng.uniform(1.0, 3.0, (24, 31))
    cost[rng.random(cost.shape) < 0.25] = np.inf
    free = np.flatnonzero(np.isfinite(cost))
    gates = rng.choice(free, 40, replace=False)
    poses = rng.choice(np.setdiff1d(free, gates), 10, replace=False)
    nodes = np.union1d(poses, gates)
    is_gate = np.zeros(cost.size, bool)
    is_gate[gates] = True
    frm, to, weight = _kernels.gate_graph(cost, nodes, is_gate, 0.5)
    graph = sparse.csr_matrix((weight, (frm, to)), shape=(len(nodes), len(nodes)))
    at = np.searchsorted(nodes, poses)
    ours = csgraph.dijkstra(graph, indices=at)[:, at]
    for a, s in enumerate(poses):
        for b, t in enumerate(poses):
            total, _ = grid_kernels.astar_kernel(cost, int(s), int(t), True, 1.0)
            assert ours[a, b] == pytest.approx(0.5 * total, rel=1e-9) if np.isfinite(total) else np.isinf(ours[a, b])
