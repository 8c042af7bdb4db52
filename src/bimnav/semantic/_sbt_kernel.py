"""Compiled SBT (numba): Gallo et al.'s Shortest Sum B-Tree over the CSR arrays of :mod:`bimnav.semantic.csr`.

Step for step the procedure of :func:`bimnav.semantic.sbt.reference_shortest_b_tree`: the same
forward-star order, the same heap keys and the same push counter breaking their ties, the same
left-to-right sums of tail labels, so its labels and predecessor hyperedges are the reference's
bit for bit, not only equal in cost.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _push(keys, ranks, size, key, rank):
    """Insert into the binary min-heap on ``(key, rank)`` held in the first ``size`` slots; returns the new size.

    ``rank`` packs the push counter above the node (``tie << 32 | node``): ordering by it is
    ordering by the counter, as the reference's ``(key, tie, node)`` tuples are ordered."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] < key or (keys[parent] == key and ranks[parent] < rank):
            break
        keys[i] = keys[parent]
        ranks[i] = ranks[parent]
        i = parent
    keys[i] = key
    ranks[i] = rank
    return size + 1


@njit(cache=True, inline="always")
def _pop(keys, ranks, size):
    """Remove the smallest entry; returns ``(its rank, the new size)``."""
    top = ranks[0]
    size -= 1
    key, rank = keys[size], ranks[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and (keys[child + 1] < keys[child]
                                 or (keys[child + 1] == keys[child] and ranks[child + 1] < ranks[child])):
            child += 1
        if key < keys[child] or (key == keys[child] and rank < ranks[child]):
            break
        keys[i] = keys[child]
        ranks[i] = ranks[child]
        i = child
    keys[i] = key
    ranks[i] = rank
    return top, size


@njit(cache=True)
def landmark_terms(vectors, target, source, k, active):
    """The terms of ALT's bound towards node ``target`` (:meth:`bimnav.semantic.landmarks.Landmarks.bound`):
    each finite ``(column, value, sign)``, and with ``source`` >= 0 only the ``active`` that bound
    the source best (a stable sort, ties in column order)."""
    t = vectors[target]
    index = np.flatnonzero(np.isfinite(t))
    values = t[index]
    signs = np.where(index < k, -1.0, 1.0)
    if source >= 0 and index.shape[0] > active:
        score = np.zeros(index.shape[0])
        for j in range(index.shape[0]):
            x = vectors[source, index[j]]
            if x != math.inf:
                score[j] = -(signs[j] * (x - values[j]))
        best = np.argsort(score, kind="mergesort")[:active]
        index, values, signs = index[best], values[best], signs[best]
    return index, values, signs


@njit(cache=True, inline="always")
def landmark_bound(v, vectors, term_index, term_value, term_sign):
    """ALT's landmark bound for node ``v`` (see :mod:`bimnav.semantic.landmarks`): the largest of its terms."""
    best = 0.0
    for j in range(term_index.shape[0]):
        x = vectors[v, term_index[j]]
        if x != math.inf:
            x = term_sign[j] * (x - term_value[j])
            if x > best:
                best = x
    return best


@njit(cache=True)
def _bound(v, cache, vectors, term_index, term_value, term_sign):
    """:func:`landmark_bound` for node ``v``, computed once per node."""
    best = cache[v]
    if best < 0.0:
        best = landmark_bound(v, vectors, term_index, term_value, term_sign)
        cache[v] = best
    return best


@njit(cache=True)
def sbt(out_ptr, out_edges, tail_size, head, weight, source, target,
        extra_edges, extra_tails, vectors, term_index, term_value, term_sign, multi_tail):
    """The labels, predecessor hyperedges and settling order of SBT from node ``source``.

    ``target`` < 0: no target. ``extra_edges``/``extra_tails``: hyperedges relaxed after a node's
    forward star when their tail is that node (the target's in-edges, on a pruned forward star).
    A potential is used when ``term_index`` is not empty; ``multi_tail``: some hyperedge has
    several tails. Returns ``(distance, predecessor, order, settled)``: ``distance[v]`` is final
    for the ``settled`` nodes ``order[:settled]`` (the source's predecessor is -1), tentative or
    inf for the others.
    """
    n = out_ptr.shape[0] - 1
    m = head.shape[0]
    guided = term_index.shape[0] > 0
    distance = np.full(n, math.inf)
    predecessor = np.full(n, -1, np.int64)
    done = np.zeros(n, np.bool_)
    order = np.empty(n, np.int64)
    cache = np.full(n if guided else 0, -1.0)
    remaining = tail_size.copy() if multi_tail else tail_size[:0]  # tails not yet settled
    tail_sum = np.zeros(m if multi_tail else 0)  # and the sum of the settled ones' labels
    # a push per relaxation that lowers a label, at most; a search for one target needs far fewer
    capacity = min(m + extra_edges.shape[0] + 1, 4096)
    keys = np.empty(capacity)
    ranks = np.empty(capacity, np.int64)
    size = 0
    tie = 0
    distance[source] = 0.0
    key = _bound(source, cache, vectors, term_index, term_value, term_sign) if guided else 0.0
    size = _push(keys, ranks, size, key, source)
    tie += 1
    settled = 0
    while size:
        rank, size = _pop(keys, ranks, size)
        u = rank & 0xFFFFFFFF
        if done[u]:
            continue
        done[u] = True
        order[settled] = u
        settled += 1
        if u == target:
            break
        du = distance[u]
        count = out_ptr[u + 1] - out_ptr[u]
        for k in range(count + extra_edges.shape[0]):
            if k < count:
                e = out_edges[out_ptr[u] + k]
            else:
                if extra_tails[k - count] != u:
                    continue
                e = extra_edges[k - count]
            w = weight[e]
            if w == math.inf:
                continue
            if tail_size[e] > 1:
                remaining[e] -= 1
                tail_sum[e] += du
                if remaining[e]:
                    continue
                label = w + tail_sum[e]
            else:
                label = w + du
            v = head[e]
            if label < distance[v] and not done[v]:
                distance[v] = label
                predecessor[v] = e
                key = label + _bound(v, cache, vectors, term_index, term_value, term_sign) if guided else label
                if size == keys.shape[0]:
                    keys = np.concatenate((keys, np.empty(size)))
                    ranks = np.concatenate((ranks, np.empty(size, np.int64)))
                size = _push(keys, ranks, size, key, (tie << 32) | v)
                tie += 1
    return distance, predecessor, order, settled


@njit(cache=True)
def b_tree_edges(predecessor, tail_ptr, tail_nodes, target):
    """The hyperedges of the B-tree that reaches ``target``, tails before heads (as the reference's
    :func:`bimnav.semantic.sbt.b_tree_edges`, on arrays; tails in ``tail_nodes`` order)."""
    n = predecessor.shape[0]
    seen = np.zeros(n, np.bool_)
    out = np.empty(n, np.int64)
    used = 0
    stack_node = np.empty(tail_nodes.shape[0] + n + 1, np.int64)
    stack_expanded = np.empty(tail_nodes.shape[0] + n + 1, np.bool_)
    stack_node[0], stack_expanded[0] = target, False
    top = 1
    while top:
        top -= 1
        node, expanded = stack_node[top], stack_expanded[top]
        e = predecessor[node]
        if expanded:
            out[used] = e
            used += 1
            continue
        if seen[node] or e < 0:
            continue
        seen[node] = True
        stack_node[top], stack_expanded[top] = node, True
        top += 1
        for j in range(tail_ptr[e], tail_ptr[e + 1]):
            stack_node[top], stack_expanded[top] = tail_nodes[j], False
            top += 1
    return out[:used]
