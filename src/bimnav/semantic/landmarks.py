"""Landmark lower bounds (ALT: A*, landmarks, triangle inequality; Goldberg & Harrelson 2005).

For a few landmark nodes L, distances from L and to L on a base weighting give, by the triangle
inequality, ``d(v, t) >= max(d(v, L) - d(t, L), d(L, t) - d(L, v))``. The bound holds for any
weighting at least as heavy as the base one — live site changes only add cost (hazards, closed
doors, recent scans), so landmarks computed on the weights without them stay valid until the
operator's profile changes. Single-tail hypergraphs only (for them SBT is Dijkstra).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from itertools import count

from bimnav.semantic.hypergraph import Hypergraph, Node
from bimnav.semantic.sbt import shortest_b_tree


class Landmarks:
    """Distances from and to ``k`` landmarks chosen far apart (farthest-first)."""

    def __init__(self, H: Hypergraph, weight: Callable[[int], float], *, k: int = 8):
        if H.has_multi_tail_edges():
            raise ValueError("landmark bounds need every hyperedge to have a single tail")
        self._vectors: dict[Node, tuple[float, ...]] = {}
        nodes = list(H.nodes)
        if not nodes:
            self.landmarks: list[Node] = []
            return
        chosen: list[Node] = []
        nearest = dict.fromkeys(nodes, math.inf)  # distance to the closest landmark so far
        froms, tos = [], []
        candidate = nodes[0]
        for _ in range(min(k, len(nodes))):
            if chosen:
                # the node farthest from every landmark so far; a node no landmark reaches
                # (another storey, another wing) counts as farthest of all
                candidate = max(nodes, key=lambda v: (nearest[v], str(v)))
                if nearest[candidate] == 0.0:
                    break
            chosen.append(candidate)
            dist_from, _ = shortest_b_tree(H, candidate, weight=weight)
            dist_to = _reverse_distances(H, candidate, weight)
            froms.append(dist_from)
            tos.append(dist_to)
            for v in nodes:
                nearest[v] = min(nearest[v], dist_from.get(v, math.inf), dist_to.get(v, math.inf))
        self.landmarks = chosen
        for v in nodes:
            self._vectors[v] = tuple(f.get(v, math.inf) for f in froms) + tuple(t.get(v, math.inf) for t in tos)
        self._k = len(chosen)

    def potential(self, target: Node, source: Node | None = None, *, active: int = 6) -> Callable[[Node], float]:
        """A consistent lower bound on the distance from any node to ``target``.

        With ``source``, only the ``active`` landmarks that bound the source best are consulted
        (the usual ALT economy: a bound costs one loop step per landmark, on every push).
        """
        if not self.landmarks:
            return lambda v: 0.0
        k = self._k
        t = self._vectors[target]
        # Each bound is sign * (vec[i] - c): d(L, t) - d(L, v) for distances from L (sign -1),
        # d(v, L) - d(t, L) for distances to L (sign +1).
        terms = [(i, t[i], -1.0) for i in range(k) if math.isfinite(t[i])]
        terms += [(k + i, t[k + i], 1.0) for i in range(k) if math.isfinite(t[k + i])]
        if source is not None and len(terms) > active:
            vec = self._vectors[source]
            terms.sort(key=lambda term: -(term[2] * (vec[term[0]] - term[1])) if math.isfinite(vec[term[0]]) else 0.0)
            terms = terms[:active]
        vectors = self._vectors
        inf = math.inf
        known: dict[Node, float] = {}  # a node is often pushed more than once

        def bound(v: Node) -> float:
            best = known.get(v)
            if best is None:
                vec = vectors[v]
                best = 0.0
                for i, c, sign in terms:
                    x = vec[i]
                    if x != inf:
                        x = sign * (x - c)
                        if x > best:
                            best = x
                known[v] = best
            return best

        return bound


def _reverse_distances(H: Hypergraph, target: Node, weight: Callable[[int], float]) -> dict[Node, float]:
    """Distances from every node to ``target`` (Dijkstra on the reversed single-tail edges)."""
    tails, incoming = H._tail, H._in
    distance = {target: 0.0}
    done: set = set()
    tie = count()
    heap = [(0.0, next(tie), target)]
    while heap:
        d, _, v = heapq.heappop(heap)
        if v in done:
            continue
        done.add(v)
        for edge_id in incoming[v]:
            w = weight(edge_id)
            if w is None or w == math.inf:
                continue
            (u,) = tails[edge_id] or (None,)  # a removed edge's weight is inf: never here
            label = d + w
            if label < distance.get(u, math.inf):
                distance[u] = label
                heapq.heappush(heap, (label, next(tie), u))
    return distance


def combined(potentials: Sequence[Callable[[Node], float]]) -> Callable[[Node], float]:
    """The largest of several consistent bounds, itself consistent."""
    first, *rest = potentials
    if not rest:
        return first
    return lambda v: max(p(v) for p in potentials)
