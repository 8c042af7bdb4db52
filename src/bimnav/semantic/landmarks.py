"""Landmark lower bounds (ALT: A*, landmarks, triangle inequality; Goldberg & Harrelson 2005).

For a few landmark nodes L, distances from L and to L on a base weighting give, by the triangle
inequality, ``d(v, t) >= max(d(v, L) - d(t, L), d(L, t) - d(L, v))``. The bound holds for any
weighting at least as heavy as the base one — live site changes only add cost (hazards, closed
doors, recent scans), so landmarks computed on the weights without them stay valid until the
operator's profile changes. Single-tail hypergraphs only (for them SBT is Dijkstra).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from bimnav.semantic import _sbt_kernel
from bimnav.semantic.hypergraph import Hypergraph, Node
from bimnav.semantic.sbt import Bound


class Landmarks:
    """Distances from and to ``k`` landmarks chosen far apart (farthest-first), computed compiled."""

    def __init__(self, H: Hypergraph, weight: Callable[[int], float] | np.ndarray, *, k: int = 8):
        if H.has_multi_tail_edges():
            raise ValueError("landmark bounds need every hyperedge to have a single tail")
        self._H = H
        self._index: dict[Node, int] = {}
        self._vectors = np.zeros((0, 0))  # node index × (distances from each landmark, then to each)
        self._k = 0
        nodes = list(H.nodes)
        if not nodes:
            self.landmarks: list[Node] = []
            return
        csr = H.csr()
        weights = csr.weights_of(weight)
        chosen: list[int] = []
        nearest = np.full(len(nodes), math.inf)  # distance to the closest landmark so far
        froms, tos = [], []
        candidate = 0
        for _ in range(min(k, len(nodes))):
            if chosen:
                # the node farthest from every landmark so far; a node no landmark reaches
                # (another storey, another wing) counts as farthest of all; ties to the greatest str
                farthest = np.flatnonzero(nearest == nearest.max())
                candidate = max(farthest.tolist(), key=lambda i: str(nodes[i]))
                if nearest[candidate] == 0.0:
                    break
            chosen.append(candidate)
            dist_from = _distances(csr.out_ptr, csr.out_edges, csr.head, weights, candidate)
            dist_to = _distances(csr.in_ptr, csr.in_edges, csr.first_tail, weights, candidate)
            froms.append(dist_from)
            tos.append(dist_to)
            nearest = np.minimum(nearest, np.minimum(dist_from, dist_to))
        self.landmarks = [nodes[i] for i in chosen]
        self._index = csr.index
        self._vectors = np.ascontiguousarray(np.column_stack(froms + tos))
        self._k = len(chosen)

    @property
    def vectors(self) -> np.ndarray:
        """Node index × (distances from each landmark, then to each): what the compiled queries read."""
        return self._vectors

    @property
    def k(self) -> int:
        """How many landmarks."""
        return self._k

    def bound(self, target: Node, source: Node | None = None, *, active: int = 6) -> Bound:
        """The arrays of a consistent lower bound on the distance from any node to ``target``, for
        :func:`bimnav.semantic.sbt.shortest_b_tree_edges` (what :meth:`potential` computes in Python).

        With ``source``, only the ``active`` landmarks that bound the source best are consulted
        (the usual ALT economy: a bound costs one loop step per landmark, on every push).
        """
        if not self.landmarks:
            return self._vectors, np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
        # Each bound is sign * (vec[i] - c): d(L, t) - d(L, v) for distances from L (sign -1),
        # d(v, L) - d(t, L) for distances to L (sign +1).
        rows = self._index
        index, values, signs = _sbt_kernel.landmark_terms(self._vectors, rows[target],
                                                          -1 if source is None else rows[source], self._k, active)
        return self._vectors, index, values, signs

    def potential(self, target: Node, source: Node | None = None, *, active: int = 6) -> Callable[[Node], float]:
        """:meth:`bound` as a Python function of a node, for :func:`bimnav.semantic.sbt.shortest_b_tree`."""
        if not self.landmarks:
            return lambda v: 0.0
        vectors, index, values, signs = self.bound(target, source, active=active)
        terms = list(zip(index.tolist(), values.tolist(), signs.tolist()))
        rows, inf = self._index, math.inf
        known: dict[Node, float] = {}  # a node is often pushed more than once

        def bound(v: Node) -> float:
            best = known.get(v)
            if best is None:
                vec = vectors[rows[v]]
                best = 0.0
                for i, c, sign in terms:
                    x = float(vec[i])
                    if x != inf:
                        x = sign * (x - c)
                        if x > best:
                            best = x
                known[v] = best
            return best

        return bound


def _distances(ptr: np.ndarray, edges: np.ndarray, far_end: np.ndarray, weights: np.ndarray, source: int) -> np.ndarray:
    """Distances from ``source`` along the stars ``ptr``/``edges`` to each edge's ``far_end``
    (forward: heads; backward: tails), by the compiled SBT; inf where not reached."""
    ones = np.ones(len(far_end), np.int64)
    no = np.zeros(0, np.int64)
    empty = np.zeros(0)
    distance, _, order, settled = _sbt_kernel.sbt(ptr, edges, ones, far_end, weights, source, -1, no, no,
                                                  np.zeros((0, 0)), no, empty, empty, False)
    final = np.full(len(distance), math.inf)
    final[order[:settled]] = distance[order[:settled]]
    return final


def combined(potentials: Sequence[Callable[[Node], float]]) -> Callable[[Node], float]:
    """The largest of several consistent bounds, itself consistent."""
    first, *rest = potentials
    if not rest:
        return first
    return lambda v: max(p(v) for p in potentials)
