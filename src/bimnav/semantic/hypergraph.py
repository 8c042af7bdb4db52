"""A directed B-hypergraph: hyperedges with a set of tail nodes and one head node.

Nodes are any hashable values; hyperedges get integer ids in insertion order and may be
parallel (same tail and head). Weights are mutable, so live site changes re-weight the graph
in place instead of rebuilding it.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bimnav.semantic.csr import CSRHypergraph, build_csr

Node = Hashable
NO_EXIT = object()  # a dead end with no way out at all


@dataclass(frozen=True)
class Hyperedge:
    """A read-only view of one hyperedge."""

    tail: frozenset
    head: Node
    weight: float
    attrs: dict[str, Any] = field(default_factory=dict)


class Hypergraph:
    """A directed B-hypergraph (Gallo, Longo, Pallottino & Nguyen 1993).

    >>> H = Hypergraph()
    >>> e = H.add_hyperedge({"a", "b"}, "c", weight=2.0, door="D1")
    >>> sorted(H.edge(e).tail), H.edge(e).head, H.edge(e).attrs["door"]
    (['a', 'b'], 'c', 'D1')
    """

    def __init__(self) -> None:
        self.nodes: dict[Node, dict[str, Any]] = {}
        # Hyperedges live in parallel lists indexed by id: the planner's inner loop reads them
        # millions of times, and list indexing is the cheapest read Python has.
        self._tail: list[frozenset | None] = []
        self._tail_size: list[int] = []
        self._head: list[Node] = []
        self._weight: list[float] = []
        self._attrs: list[dict[str, Any]] = []
        self._in: dict[Node, list[int]] = {}
        self._out: dict[Node, list[int]] = {}
        self._multi_tail_edges = 0
        self._dead_ends: dict[Node, object] | None = None
        self._live_out: dict[Node, list[int]] | None = None
        self._csr: CSRHypergraph | None = None

    # -- building -----------------------------------------------------------------------------
    def add_node(self, node: Node, **attrs: Any) -> None:
        """Add ``node`` (or update its attributes)."""
        if node not in self.nodes:
            self._csr = None
            self.nodes[node] = {}
            self._in[node] = []
            self._out[node] = []
        self.nodes[node].update(attrs)

    def add_nodes(self, items: Iterable[tuple[Node, dict[str, Any]]]) -> None:
        """:meth:`add_node` for many ``(node, attrs)`` at once; a new node keeps the ``attrs`` dict given
        (not a copy), a known one is updated from it."""
        nodes, into, out = self.nodes, self._in, self._out
        added = False
        for node, attrs in items:
            if node in nodes:
                nodes[node].update(attrs)
                continue
            nodes[node] = attrs
            into[node] = []
            out[node] = []
            added = True
        if added:
            self._csr = None

    def add_hyperedge(self, tail: Iterable[Node], head: Node, weight: float = 1.0, **attrs: Any) -> int:
        """Add a hyperedge from the set ``tail`` to ``head``; return its id. Missing nodes are added."""
        tail_set = frozenset(tail)
        if not tail_set:
            raise ValueError("a hyperedge needs at least one tail node")
        if head in tail_set:
            raise ValueError(f"hyperedge head {head!r} is also in its tail")
        _check_weight(weight)
        for node in (*tail_set, head):
            self.add_node(node)
        edge_id = len(self._head)
        self._tail.append(tail_set)
        self._tail_size.append(len(tail_set))
        self._head.append(head)
        self._weight.append(float(weight))
        self._attrs.append(dict(attrs))
        self._in[head].append(edge_id)
        for node in tail_set:
            self._out[node].append(edge_id)
        self._multi_tail_edges += len(tail_set) > 1
        self._dead_ends = self._live_out = self._csr = None
        return edge_id

    def add_single_tail_hyperedges(self, tails: Sequence[Node], heads: Sequence[Node], weight: float = 1.0,
                                   attrs: Sequence[dict[str, Any]] | None = None) -> range:
        """:meth:`add_hyperedge` for many one-tail hyperedges between nodes already in the graph, in
        order; returns their ids."""
        if len(tails) != len(heads) or (attrs is not None and len(attrs) != len(tails)):
            raise ValueError("one tail, one head (and one attrs dict) per hyperedge")
        nodes = self.nodes
        for tail, head in zip(tails, heads):
            if tail == head:
                raise ValueError(f"hyperedge head {head!r} is also in its tail")
            if tail not in nodes or head not in nodes:
                raise KeyError(f"node {tail if tail not in nodes else head!r} is not in the hypergraph")
        _check_weight(weight)
        first = len(self._head)
        ids = range(first, first + len(tails))
        sets: dict[Node, frozenset] = {}  # one frozenset per tail node, shared (they are immutable)
        self._tail.extend([sets.get(t) or sets.setdefault(t, frozenset((t,))) for t in tails])
        self._tail_size.extend([1] * len(tails))
        self._head.extend(heads)
        self._weight.extend([float(weight)] * len(tails))
        self._attrs.extend([dict(a) for a in attrs] if attrs is not None else [{} for _ in tails])
        into, out = self._in, self._out
        for e, tail, head in zip(ids, tails, heads):
            into[head].append(e)
            out[tail].append(e)
        self._dead_ends = self._live_out = self._csr = None
        return ids

    def set_weight(self, edge_id: int, weight: float) -> None:
        """Change a hyperedge's weight; ``math.inf`` makes it unusable until changed back."""
        self._check_id(edge_id)
        _check_weight(weight)
        self._weight[edge_id] = float(weight)
        if self._csr is not None:
            self._csr.weight[edge_id] = float(weight)

    def set_weights(self, edge_ids, weights) -> None:
        """:meth:`set_weight` for many hyperedges at once (arrays of ids and weights)."""
        ids = np.asarray(edge_ids, np.int64)
        values = np.asarray(weights, float)
        if ids.shape != values.shape:
            raise ValueError("one weight per hyperedge id")
        if len(ids) and (ids.min() < 0 or ids.max() >= len(self._tail)):
            raise KeyError(f"no hyperedge {int(ids.max() if ids.max() >= len(self._tail) else ids.min())}")
        if not (values >= 0.0).all():  # NaN fails this too
            raise ValueError(f"hyperedge weights must be non-negative, got {values[~(values >= 0.0)][0]!r}")
        removed = [e for e in ids.tolist() if self._tail[e] is None]
        if removed:
            raise KeyError(f"no hyperedge {removed[0]}")
        if len(ids) == len(self._weight) and (ids == np.arange(len(ids))).all():
            self._weight = values.tolist()
        else:
            stored = self._weight
            for e, w in zip(ids.tolist(), values.tolist()):
                stored[e] = w
        if self._csr is not None:
            self._csr.weight[ids] = values

    def remove_hyperedge(self, edge_id: int) -> None:
        self._check_id(edge_id)
        self._in[self._head[edge_id]].remove(edge_id)
        for node in self._tail[edge_id] or ():
            self._out[node].remove(edge_id)
        self._multi_tail_edges -= self._tail_size[edge_id] > 1
        self._dead_ends = self._live_out = self._csr = None
        self._tail[edge_id] = None
        self._weight[edge_id] = math.inf

    # -- reading ------------------------------------------------------------------------------
    def edge(self, edge_id: int) -> Hyperedge:
        self._check_id(edge_id)
        return Hyperedge(self._tail[edge_id] or frozenset(), self._head[edge_id], self._weight[edge_id],
                         self._attrs[edge_id])

    def weight(self, edge_id: int) -> float:
        self._check_id(edge_id)
        return self._weight[edge_id]

    def edges(self) -> Iterator[tuple[int, Hyperedge]]:
        return ((i, self.edge(i)) for i, tail in enumerate(self._tail) if tail is not None)

    def in_edges(self, node: Node) -> list[int]:
        """Ids of the hyperedges whose head is ``node``."""
        return list(self._in[node])

    def out_edges(self, node: Node) -> list[int]:
        """Ids of the hyperedges with ``node`` in their tail (its forward star)."""
        return list(self._out[node])

    def number_of_nodes(self) -> int:
        return len(self.nodes)

    def number_of_edges(self) -> int:
        return sum(1 for t in self._tail if t is not None)

    def has_multi_tail_edges(self) -> bool:
        return self._multi_tail_edges > 0

    def dead_ends(self) -> dict[Node, object]:
        """Nodes that lead back only to one neighbour (or nowhere): node -> that neighbour, or NO_EXIT.

        On a single-tail hypergraph such a node cannot lie inside a shortest path to any other node,
        so a search for one target need not expand it (most offices off a corridor are such nodes).
        """
        if self._dead_ends is None:
            dead: dict[Node, object] = {}
            for node, edge_ids in self._out.items():
                exits = {self._head[e] for e in edge_ids}
                if len(exits) <= 1:
                    dead[node] = exits.pop() if exits else NO_EXIT
            self._dead_ends = dead
        return self._dead_ends

    def live_out(self) -> dict[Node, list[int]]:
        """Each node's forward star less the hyperedges into dead ends that lead straight back to it:
        what a single-target search needs to look at (the target's own in-edges aside)."""
        if self._live_out is None:
            dead = self.dead_ends()
            self._live_out = {
                node: [e for e in edges if dead.get(self._head[e], self._head[e]) not in (node, NO_EXIT)]
                for node, edges in self._out.items()
            }
        return self._live_out

    def csr(self) -> CSRHypergraph:
        """The hypergraph in CSR form for the compiled kernels, built on first use after a structural change."""
        if self._csr is None:
            self._csr = build_csr(self)
        return self._csr

    def __contains__(self, node: object) -> bool:
        return node in self.nodes

    def _check_id(self, edge_id: int) -> None:
        if not (0 <= edge_id < len(self._tail)) or self._tail[edge_id] is None:
            raise KeyError(f"no hyperedge {edge_id}")


def _check_weight(weight: float) -> None:
    if not (weight >= 0.0) or math.isnan(weight):
        raise ValueError(f"hyperedge weights must be non-negative, got {weight!r}")
