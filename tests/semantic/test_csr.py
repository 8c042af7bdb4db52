"""build_csr (stars by a stable sort) against the node-by-node build it replaced, kept here as the reference,
on random hypergraphs with one to three tails, removed hyperedges, isolated nodes and none at all."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from bimnav.semantic import Hypergraph
from bimnav.semantic.csr import build_csr


def reference_build_csr(H):
    """semantic.csr.build_csr as it was (bimnav at f8c3ece), its arrays only."""
    nodes = list(H.nodes)
    index = {v: i for i, v in enumerate(nodes)}

    def stars(lists):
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
    return dict(nodes=nodes, index=index, out_ptr=out_ptr, out_edges=out_edges, in_ptr=in_ptr, in_edges=in_edges,
                tail_ptr=tail_ptr, tail_nodes=tail_nodes, tail_size=tail_size, head=head, weight=weight,
                first_tail=first_tail, multi_tail=H.has_multi_tail_edges())


def _random(seed: int) -> Hypergraph:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 60))
    H = Hypergraph()
    for v in rng.permutation(n).tolist():  # node order is not id order
        H.add_node(f"n{v}")
    multi = rng.random() < 0.5
    for _ in range(int(rng.integers(0, 200))):
        k = int(rng.choice([1, 2, 3])) if multi and n > 3 else 1
        if n < k + 1:
            break
        chosen = rng.choice(n, size=k + 1, replace=False).tolist()
        H.add_hyperedge([f"n{v}" for v in chosen[:-1]], f"n{chosen[-1]}", float(rng.random()))
    edges = [e for e, _ in H.edges()]
    for e in rng.choice(edges, size=min(len(edges), int(rng.integers(0, 12))), replace=False).tolist() if edges else []:
        H.remove_hyperedge(e)
    if rng.random() < 0.3:
        H.add_node("extra")  # an isolated node, added after the hyperedges
    return H


@pytest.mark.parametrize("seed", range(300))
def test_csr_arrays_are_the_reference_build(seed):
    H = _random(seed)
    ours, theirs = build_csr(H), reference_build_csr(H)
    for f in fields(ours):
        if f.name.startswith("_"):
            continue
        a, b = getattr(ours, f.name), theirs[f.name]
        if isinstance(b, np.ndarray):
            assert a.dtype == b.dtype and np.array_equal(a, b), f.name
        else:
            assert a == b, f.name


def test_an_empty_hypergraph():
    csr = build_csr(Hypergraph())
    assert len(csr.out_ptr) == 1 and len(csr.head) == 0 and len(csr.tail_nodes) == 0
