"""A hypergraph in compressed sparse row (CSR) form, for the compiled SBT.

Nodes become indices ``0 … n-1`` in the hypergraph's insertion order; each node's forward star
(the hyperedges with it in their tail) and backward star (those with it as head) are slices of
flat id arrays, in the order the :class:`~bimnav.semantic.hypergraph.Hypergraph` keeps them;
tails are flattened with offsets. The weights are an array that
:meth:`Hypergraph.set_weight` keeps in step, so live re-pricing needs no rebuild.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from bimnav.semantic.hypergraph import Hypergraph, Node


@dataclass
class CSRHypergraph:
    """The arrays of one hypergraph's structure; ``weight`` is the live copy of its weights (inf: unusable)."""

    nodes: list  # index -> node
    index: dict  # node -> index
    out_ptr: np.ndarray
    out_edges: np.ndarray
    in_ptr: np.ndarray
    in_edges: np.ndarray
    tail_ptr: np.ndarray  # hyperedge e's tail is tail_nodes[tail_ptr[e]:tail_ptr[e + 1]]
    tail_nodes: np.ndarray
    tail_size: np.ndarray
    head: np.ndarray
    weight: np.ndarray
    first_tail: np.ndarray  # each hyperedge's first tail node (its only one, single-tail; -1 if removed)
    multi_tail: bool
    _live: tuple[np.ndarray, np.ndarray] | None = None

    def live_out(self) -> tuple[np.ndarray, np.ndarray]:
        """The forward stars less the hyperedges into dead ends that lead straight back (or nowhere):
        :meth:`Hypergraph.live_out` in CSR form."""
        if self._live is None:
            n = len(self.nodes)
            exits_lo = np.full(n, np.iinfo(np.int64).max)
            exits_hi = np.full(n, -1)
            owner = np.repeat(np.arange(n), np.diff(self.out_ptr))
            heads = self.head[self.out_edges]
            np.minimum.at(exits_lo, owner, heads)
            np.maximum.at(exits_hi, owner, heads)
            no_exit = np.diff(self.out_ptr) == 0
            one_exit = ~no_exit & (exits_lo == exits_hi)
            back = np.where(one_exit, exits_lo, -1)  # a dead end's one neighbour
            h = heads
            keep = ~(no_exit[h] | (one_exit[h] & (back[h] == owner)))
            counts = np.bincount(owner[keep], minlength=n)
            self._live = (np.concatenate(([0], np.cumsum(counts))).astype(np.int64), self.out_edges[keep])
        return self._live

    def weights_of(self, weight) -> np.ndarray:
        """The stored weights, or ``weight(edge_id)`` for each hyperedge (None or inf: unusable), or
        ``weight`` itself when it is an array of them."""
        if weight is None:
            return self.weight
        if isinstance(weight, np.ndarray):
            return np.where(self.tail_size == 0, math.inf, weight).astype(float)
        values = [math.inf if size == 0 else weight(e) for e, size in enumerate(self.tail_size.tolist())]
        return np.array([math.inf if w is None else w for w in values], float)


def build_csr(H: Hypergraph) -> CSRHypergraph:
    """The CSR arrays of ``H``: a pass over the tails and heads to index them, the stars by a stable sort.

    A node's forward (backward) star lists its hyperedges in increasing id, as the hypergraph's own
    lists do (hyperedges are only ever appended, with the next id, or removed): the stable sort of the
    tail (head) memberships by node gives those lists, concatenated in node order."""
    nodes: list[Node] = list(H.nodes)
    index = {v: i for i, v in enumerate(nodes)}
    n, m = len(nodes), len(H._head)
    tails = H._tail
    tail_size = np.array([0 if t is None else len(t) for t in tails] if H._multi_tail_edges or None in tails
                         else H._tail_size, np.int64).reshape(m)
    tail_ptr = np.zeros(m + 1, np.int64)
    np.cumsum(tail_size, out=tail_ptr[1:])
    members = [index[v] for t in tails if t is not None for v in t]  # a frozenset's own order, as SBT reads it
    tail_nodes = np.array(members, np.int64).reshape(int(tail_ptr[-1]))
    head = np.array([index[v] for v in H._head], np.int64).reshape(m)
    present = tail_size > 0

    def stars(owner: np.ndarray, edge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        order = np.argsort(owner, kind="stable")
        ptr = np.zeros(n + 1, np.int64)
        np.cumsum(np.bincount(owner, minlength=n), out=ptr[1:])
        return ptr, edge[order]

    ids = np.arange(m, dtype=np.int64)
    out_ptr, out_edges = stars(tail_nodes, np.repeat(ids, tail_size))
    in_ptr, in_edges = stars(head[present], ids[present])
    weight = np.array(H._weight, float).reshape(m)
    first_tail = np.full(m, -1, np.int64)
    first_tail[present] = tail_nodes[tail_ptr[:-1][present]]
    return CSRHypergraph(nodes, index, out_ptr, out_edges, in_ptr, in_edges, tail_ptr, tail_nodes, tail_size,
                         head, weight, first_tail, H.has_multi_tail_edges())
