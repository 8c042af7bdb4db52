"""The room planner's query, compiled (numba): the guided SBT towards one room and the route's sums, in one call.

:func:`route_search` is :func:`bimnav.semantic._sbt_kernel.sbt` as the planner runs it — single-tail
hyperedges, the pruned forward stars (:meth:`bimnav.semantic.csr.CSRHypergraph.live_out`) with the
target's in-edges added back, the landmarks' bound — step for step: the same relaxation order, heap keys
and push counter, so it settles the same nodes and finds the same predecessor hyperedges. What differs is
the bookkeeping around it, which the cold query paid for in cache misses:

- the per-node state lives in one ``(n, 4)`` array kept between queries (label, bound, stamp,
  predecessor: one cache line a node), stamped with a query counter instead of allocated and cleared
  (``2 g``: labelled in query ``g``; ``2 g + 1``: settled);
- the heap's arrays are kept too, sized once for the most pushes a query can make;
- the landmark terms, the walk back from the target and the route's sums (:func:`route_sums`) happen
  in the same call, on flat per-passage arrays the planner made when it was built.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bimnav.semantic._sbt_kernel import _pop, _push, landmark_bound, landmark_terms

LABEL, BOUND, STAMP, PRED = 0, 1, 2, 3


@njit(cache=True, inline="always")
def _node_bound(state, v, vectors, term_index, term_value, term_sign):
    """:func:`~bimnav.semantic._sbt_kernel.landmark_bound` for node ``v``, stored in its state row."""
    best = landmark_bound(v, vectors, term_index, term_value, term_sign)
    state[v, BOUND] = best
    return best


@njit(cache=True)
def route_sums(edges, fixed, gaps, gap_count, t0, t1, t2, t3):
    """A route's weighted static terms and length: ``t0 … t3`` (the start room's share) plus ``fixed[e, j]``
    edge after edge, and its passages' gaps added one after another from 0, both left to right as the
    Python sums they replace (so equal to the bit). Returns ``(distance, door, material, area, length)``."""
    length = 0.0
    for i in range(edges.shape[0]):
        e = edges[i]
        t0 += fixed[e, 0]
        t1 += fixed[e, 1]
        t2 += fixed[e, 2]
        t3 += fixed[e, 3]
        for j in range(gap_count[e]):
            length += gaps[e, j]
    return t0, t1, t2, t3, length


@njit(cache=True)
def route_search(out_ptr, out_edges, in_ptr, in_edges, first_tail, head, weight,
                 vectors, k, active, source, target, state, keys, ranks, counter,
                 fixed, gaps, gap_count, start_share, count_start):
    """The least-weight chain of passages from node ``source`` to node ``target``, and its sums.

    ``out_ptr``/``out_edges``: the pruned forward stars; ``in_ptr``/``in_edges``: the backward stars
    (the target's in-edges are relaxed after a node's forward star when it is their tail, as
    :func:`bimnav.semantic.sbt.shortest_b_tree_edges` adds them); ``vectors``/``k``/``active``: the
    landmarks (:class:`bimnav.semantic.landmarks.Landmarks`; no columns: unguided). ``state``,
    ``keys``, ``ranks`` and ``counter`` are the kept work arrays; ``start_share``: each node's weighted
    material and area terms, the start's counted when ``count_start``. Returns the passages in order (empty,
    with a NaN length, when the target is not reached) and :func:`route_sums`' five sums.
    """
    gen = counter[0] + 1
    counter[0] = gen
    labelled = 2.0 * gen
    settled_mark = labelled + 1.0
    if vectors.shape[1] > 0:
        term_index, term_value, term_sign = landmark_terms(vectors, target, source, k, active)
    else:
        term_index, term_value, term_sign = np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
    guided = term_index.shape[0] > 0
    extra_lo, extra_hi = in_ptr[target], in_ptr[target + 1]
    n_extra = extra_hi - extra_lo
    size = 0
    tie = 0
    state[source, LABEL] = 0.0
    state[source, PRED] = -1.0
    state[source, STAMP] = labelled
    key = _node_bound(state, source, vectors, term_index, term_value, term_sign) if guided else 0.0
    size = _push(keys, ranks, size, key, source)
    tie += 1
    found = False
    while size:
        rank, size = _pop(keys, ranks, size)
        u = rank & 0xFFFFFFFF
        if state[u, STAMP] == settled_mark:
            continue
        state[u, STAMP] = settled_mark
        if u == target:
            found = True
            break
        du = state[u, LABEL]
        lo = out_ptr[u]
        count = out_ptr[u + 1] - lo
        for j in range(count + n_extra):
            if j < count:
                e = out_edges[lo + j]
            else:
                e = in_edges[extra_lo + j - count]
                if first_tail[e] != u:
                    continue
            w = weight[e]
            if w == math.inf:
                continue
            label = w + du
            v = head[e]
            stamp = state[v, STAMP]
            if stamp == settled_mark:
                continue
            if stamp != labelled:  # not reached yet in this query: its label is inf, its bound unknown
                state[v, STAMP] = labelled
                state[v, LABEL] = label
                state[v, PRED] = e
                bound = _node_bound(state, v, vectors, term_index, term_value, term_sign) if guided else 0.0
            elif label < state[v, LABEL]:
                state[v, LABEL] = label
                state[v, PRED] = e
                bound = state[v, BOUND] if guided else 0.0
            else:
                continue
            size = _push(keys, ranks, size, label + bound if guided else label, (tie << 32) | v)
            tie += 1
    if not found:
        return np.zeros(0, np.int64), 0.0, 0.0, 0.0, 0.0, math.nan
    steps = 0
    v = target
    while v != source:
        steps += 1
        v = first_tail[np.int64(state[v, PRED])]
    edges = np.empty(steps, np.int64)
    v = target
    for i in range(steps - 1, -1, -1):
        e = np.int64(state[v, PRED])
        edges[i] = e
        v = first_tail[e]
    t2 = t3 = 0.0
    if count_start:  # the start room's own terms (Eq. 2), added to 0.0 as the sums always began
        t2 += start_share[source, 0]
        t3 += start_share[source, 1]
    t0, t1, t2, t3, length = route_sums(edges, fixed, gaps, gap_count, 0.0, 0.0, t2, t3)
    return edges, t0, t1, t2, t3, length
