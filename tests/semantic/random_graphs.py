"""Random single-tail hypergraphs beside the same graph in networkx (the lightest edge of each pair kept),
for the tests that check bimnav's searches against networkx's."""

from __future__ import annotations

import networkx as nx
import numpy as np

from bimnav.semantic import Hypergraph


def random_pair(seed: int, *, nodes: int, hyperedges: int, max_weight: float):
    """``(hypergraph, digraph, rng)`` drawn from ``seed``; the generator is handed on for the test's queries."""
    rng = np.random.default_rng(seed)
    H, G = Hypergraph(), nx.DiGraph()
    for v in range(nodes):
        H.add_node(v)
        G.add_node(v)
    for _ in range(hyperedges):
        a, b = (int(x) for x in rng.choice(nodes, 2, replace=False))
        w = float(rng.uniform(0.1, max_weight))
        H.add_hyperedge([a], b, w)
        if not G.has_edge(a, b) or G[a][b]["weight"] > w:
            G.add_edge(a, b, weight=w)
    return H, G, rng
