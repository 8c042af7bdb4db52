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
    """The CSR arrays of ``H`` (O(size) Python work, once per structural change)."""
    nodes: list[Node] = list(H.nodes)
    index = {v: i for i, v in enumerate(nodes)}

    def stars(lists: dict) -> tuple[np.ndarray, np.ndarray]:
        counts = [len(lists[v]) for v in nodes]
        ptr = np.zeros(len(nodes) + 1, np.int64)
        np.cumsum(counts, out=ptr[1:])
        flat = np.fromiter((e for v in nodes for e in lists[v]), np.int64, int(ptr[-1]))
        return ptr, flat

    out_ptr, out_edges = stars(H._out)
    in_ptr, in_edges = stars(H._in)
    tail_size = np.array([0 if t is None else len(t) for t in H._tail], np.int64)
    tail_ptr = np.zeros(len(tail_size) + 1, np.int64)
    np.cumsum(tail_size, out=tail_ptr[1:])
    tail_nodes = np.fromiter((index[v] for t in H._tail if t is not None for v in t), np.int64, int(tail_ptr[-1]))
    head = np.fromiter((index[v] for v in H._head), np.int64, len(H._head))
    weight = np.array(H._weight, float)
    first_tail = np.full(len(head), -1, np.int64)
    present = tail_size > 0
    first_tail[present] = tail_nodes[tail_ptr[:-1][present]]
    return CSRHypergraph(nodes, index, out_ptr, out_edges, in_ptr, in_edges, tail_ptr, tail_nodes, tail_size,
                         head, weight, first_tail, H.has_multi_tail_edges())
