"""Shortest Sum B-Tree: Gallo, Longo, Pallottino & Nguyen (1993), "Directed hypergraphs and
applications", Discrete Applied Mathematics 42, procedure SBT with the additive weighting function.

With the sum weighting, the weight of a node is ``d(v) = min over hyperedges e into v of
w(e) + Σ_{u ∈ tail(e)} d(u)``, and a hyperedge can be used only once every node of its tail has
been reached. SBT is Dijkstra's label-setting method generalised to hyperedges: each hyperedge
keeps a count of tail nodes not yet settled, and is relaxed when the count reaches zero, at which
point the sum of its tail labels is final.

>>> H = Hypergraph()
>>> for tail, head, w in [(["s"], "a", 1.0), (["s"], "b", 2.0), (["a", "b"], "t", 0.5), (["s"], "t", 4.0)]:
...     _ = H.add_hyperedge(tail, head, w)
>>> distance, predecessor = shortest_b_tree(H, "s")
>>> distance  # d(t) = 0.5 + d(a) + d(b) = 3.5 beats the direct hyperedge's 4.0
{'s': 0.0, 'a': 1.0, 'b': 2.0, 't': 3.5}
>>> predecessor
{'s': None, 'a': 0, 'b': 1, 't': 2}

Without ``b`` (its only hyperedge made unusable) the two-tail hyperedge never fires:

>>> shortest_b_tree(H, "s", weight=lambda e: math.inf if e == 1 else H.weight(e))[0]
{'s': 0.0, 'a': 1.0, 't': 4.0}
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from itertools import count

import numpy as np

from bimnav.semantic import _sbt_kernel
from bimnav.semantic.csr import CSRHypergraph
from bimnav.semantic.hypergraph import Hypergraph, Node

WeightFn = Callable[[int], float | None]


def shortest_b_tree(H: Hypergraph, source: Node, *, target: Node | None = None, weight: WeightFn | None = None,
                    potential: Callable[[Node], float] | None = None) -> tuple[dict[Node, float], dict[Node, int | None]]:
    """Shortest sum B-tree from ``source``: ``(distance, predecessor)``.

    ``distance[source] == 0``; for every other node ``v`` reached, ``distance[v]`` is the least
    ``w(e) + Σ distance[u] for u in tail(e)`` over hyperedges ``e`` into ``v``, and
    ``predecessor[v]`` the id of that hyperedge (None for the source). Unreachable nodes are absent.
    Runs in O(size · log n) with a binary heap, compiled (:mod:`bimnav.semantic._sbt_kernel`) over
    the hypergraph's CSR arrays; with a ``potential`` function, in Python
    (:func:`reference_shortest_b_tree`, which gives the same answers).

    ``weight(edge_id)`` overrides the stored weights (None or inf: the hyperedge is unusable).
    With ``target``, the search stops once the target's label is final, only final labels are
    returned, and (on single-tail hypergraphs) dead ends that cannot lead to the target are skipped.
    ``potential(v)``, a consistent lower bound on the distance from ``v`` to ``target``,
    steers the search towards it (A*); it is only valid when every hyperedge has a single tail.
    The module's docstring has examples.
    """
    _check(H, source, potential)
    if potential is not None:
        return reference_shortest_b_tree(H, source, target=target, weight=weight, potential=potential)
    csr = H.csr()
    distance, predecessor, order, settled = _search(csr, source, target, csr.weights_of(weight), None)
    reached = order[:settled]
    nodes = csr.nodes
    names = [nodes[i] for i in reached.tolist()]
    edges = [None if e < 0 else e for e in predecessor[reached].tolist()]
    return dict(zip(names, distance[reached].tolist())), dict(zip(names, edges))


Bound = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # ALT: vectors (n × 2k), term indices, values, signs
_UNGUIDED: Bound = (np.zeros((0, 0)), np.zeros(0, np.int64), np.zeros(0), np.zeros(0))


def shortest_b_tree_edges(H: Hypergraph, source: Node, target: Node, *, weight: WeightFn | np.ndarray | None = None,
                          bound: Bound | None = None) -> list[int] | None:
    """The hyperedges of a shortest B-tree from ``source`` that reaches ``target``, tails before heads
    (:func:`b_tree_edges` of :func:`shortest_b_tree`'s answer), or None when ``target`` is not reached;
    all compiled. ``bound``: landmark arrays (:meth:`bimnav.semantic.landmarks.Landmarks.bound`)
    in place of a ``potential`` function, single-tail hypergraphs only."""
    _check(H, source, bound)
    csr = H.csr()
    _, predecessor, order, settled = _search(csr, source, target, csr.weights_of(weight), bound)
    goal = csr.index.get(target, -1)
    if goal < 0 or order[settled - 1] != goal:  # a search for a target ends on it, if it reaches it
        return None
    return _sbt_kernel.b_tree_edges(predecessor, csr.tail_ptr, csr.tail_nodes, goal).tolist()


def _check(H: Hypergraph, source: Node, potential: object) -> None:
    if source not in H:
        raise KeyError(f"source {source!r} is not in the hypergraph")
    if potential is not None and H.has_multi_tail_edges():
        raise ValueError("a potential (A*) is only valid when every hyperedge has a single tail")


def _search(csr: CSRHypergraph, source: Node, target: Node | None, weights: np.ndarray, bound: Bound | None):
    """The compiled search, on the forward stars :func:`_forward_stars` picks for the reference."""
    goal = -1 if target is None else csr.index.get(target, -2)  # -2: a target not in the graph, never reached
    extra = _NO_EDGES
    if target is None or csr.multi_tail:
        out_ptr, out_edges = csr.out_ptr, csr.out_edges
    else:
        out_ptr, out_edges = csr.live_out()
        if goal >= 0:
            extra = csr.in_edges[csr.in_ptr[goal]:csr.in_ptr[goal + 1]]
    vectors, term_index, term_value, term_sign = bound or _UNGUIDED
    return _sbt_kernel.sbt(out_ptr, out_edges, csr.tail_size, csr.head, weights, csr.index[source], goal,
                           extra, csr.first_tail[extra],
                           vectors, term_index, term_value, term_sign, csr.multi_tail)


_NO_EDGES = np.zeros(0, np.int64)


def reference_shortest_b_tree(H: Hypergraph, source: Node, *, target: Node | None = None, weight: WeightFn | None = None,
                    potential: Callable[[Node], float] | None = None) -> tuple[dict[Node, float], dict[Node, int | None]]:
    """:func:`shortest_b_tree` in pure Python: the reference the compiled kernel is tested against,
    and the search a ``potential`` given as a Python function runs.

    ``distance[source] == 0``; for every other node ``v`` reached, ``distance[v]`` is the least
    ``w(e) + Σ distance[u] for u in tail(e)`` over hyperedges ``e`` into ``v``, and
    ``predecessor[v]`` the id of that hyperedge (None for the source). Unreachable nodes are absent.
    Runs in O(size · log n) with a binary heap.

    ``weight(edge_id)`` overrides the stored weights (None or inf: the hyperedge is unusable).
    With ``target``, the search stops once the target's label is final, only final labels are
    returned, and (on single-tail hypergraphs) dead ends that cannot lead to the target are skipped.
    ``potential(v)``, a consistent lower bound on the distance from ``v`` to ``target``,
    steers the search towards it (A*); it is only valid when every hyperedge has a single tail.
    The module's docstring has examples.
    """
    _check(H, source, potential)
    heads, tail_size, weights = H._head, H._tail_size, H._weight
    inf = math.inf
    label_of: dict[Node, float] = {source: 0.0}  # tentative labels
    via: dict[Node, int | None] = {source: None}
    distance: dict[Node, float] = {}  # final labels, in the order nodes are settled
    predecessor: dict[Node, int | None] = {}
    waiting: dict[int, list[float]] = {}  # multi-tail edge -> [unsettled tails, sum of settled labels]
    tie = count()  # equal keys must never compare nodes, which may not be orderable
    push, pop, tentative = heapq.heappush, heapq.heappop, label_of.get
    heap = [(potential(source) if potential else 0.0, next(tie), source)]
    out, into_target = _forward_stars(H, target)
    while heap:
        u = pop(heap)[2]
        if u in distance:
            continue
        du = distance[u] = label_of[u]
        predecessor[u] = via[u]
        if u == target:
            break
        extra = into_target.get(u)
        for edge_id in (out[u] + extra if extra else out[u]):
            w = weights[edge_id] if weight is None else weight(edge_id)
            if w is None or w == inf:
                continue
            if tail_size[edge_id] > 1:
                state = waiting.setdefault(edge_id, [tail_size[edge_id], 0.0])
                state[0] -= 1
                state[1] += du
                if state[0]:
                    continue
                label = w + state[1]
            else:
                label = w + du
            v = heads[edge_id]
            if label < tentative(v, inf) and v not in distance:
                label_of[v] = label
                via[v] = edge_id
                push(heap, (label + potential(v) if potential else label, next(tie), v))
    return distance, predecessor


def _forward_stars(H: Hypergraph, target: Node | None) -> tuple[dict[Node, list[int]], dict[Node, list[int]]]:
    """Each node's out-edges, and the target's in-edges by tail (to add back).

    Searching for one target on single-tail edges, a dead end (a room whose only way out is the
    way in) is never worth expanding; with multi-tail edges its label may be a tail's. Such edges
    are left out of the forward stars up front, the target's own in-edges excepted.
    """
    if target is None or H.has_multi_tail_edges():
        return H._out, {}
    into_target: dict[Node, list[int]] = {}
    for edge_id in H._in.get(target, ()):
        for tail in H._tail[edge_id] or ():
            into_target.setdefault(tail, []).append(edge_id)
    return H.live_out(), into_target


def b_tree_edges(H: Hypergraph, predecessor: dict[Node, int | None], target: Node) -> list[int]:
    """The hyperedges of the B-tree that reaches ``target``, tails before heads.

    For a hypergraph whose hyperedges all have one tail this is the path from the source.

    >>> H = Hypergraph()
    >>> ids = [H.add_hyperedge(["s"], "a", 1.0), H.add_hyperedge(["a"], "b", 1.0), H.add_hyperedge(["s"], "b", 3.0)]
    >>> b_tree_edges(H, shortest_b_tree(H, "s")[1], "b")  # s -> a -> b (2.0), not s -> b (3.0)
    [0, 1]
    """
    if target not in predecessor:
        raise KeyError(f"{target!r} was not reached")
    order: list[int] = []
    seen: set[Node] = set()
    stack: list[tuple[Node, bool]] = [(target, False)]
    while stack:
        node, expanded = stack.pop()
        edge_id = predecessor[node]
        if expanded:  # pushed expanded only with its edge (below)
            order.append(edge_id)  # type: ignore[arg-type]
            continue
        if node in seen or edge_id is None:
            continue
        seen.add(node)
        stack.append((node, True))
        stack.extend((tail, False) for tail in H.edge(edge_id).tail)
    return order
