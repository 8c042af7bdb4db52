"""The directed B-hypergraph: its stars, weights and removals against a plain list of (tail, head,
weight) kept beside it, its dead ends and pruned stars against their definitions, its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.semantic import Hypergraph
from bimnav.semantic.hypergraph import NO_EXIT


@pytest.mark.parametrize("seed", range(5))
def test_stars_and_weights_follow_a_plain_edge_list_through_adds_changes_and_removals(seed):
    rng = np.random.default_rng(seed)
    H, plain = Hypergraph(), {}
    nodes = list(range(15))
    for v in nodes:
        H.add_node(v, name=f"n{v}")
    for _ in range(200):
        action = rng.choice(["add", "weight", "remove"], p=[0.6, 0.3, 0.1]) if plain else "add"
        if action == "add":
            k = int(rng.integers(1, 4))
            picked = [int(x) for x in rng.choice(nodes, k + 1, replace=False)]
            w = float(rng.uniform(0, 3))
            plain[H.add_hyperedge(picked[:-1], picked[-1], w, door=f"D{len(plain)}")] = (frozenset(picked[:-1]), picked[-1], w)
        elif action == "weight":
            e = int(rng.choice(list(plain)))
            w = math.inf if rng.random() < 0.2 else float(rng.uniform(0, 3))
            H.set_weight(e, w)
            plain[e] = (*plain[e][:2], w)
        else:
            e = int(rng.choice(list(plain)))
            H.remove_hyperedge(e)
            del plain[e]
    assert H.number_of_edges() == len(plain) and H.number_of_nodes() == 15
    assert {e: (edge.tail, edge.head, edge.weight) for e, edge in H.edges()} == plain
    for v in nodes:
        assert sorted(H.in_edges(v)) == sorted(e for e, (_, h, _) in plain.items() if h == v)
        assert sorted(H.out_edges(v)) == sorted(e for e, (t, _, _) in plain.items() if v in t)
    assert H.has_multi_tail_edges() == any(len(t) > 1 for t, _, _ in plain.values())
    ids = np.array(sorted(plain), np.int64)
    values = rng.uniform(0, 2, len(ids))
    H.set_weights(ids, values)
    assert [H.weight(int(e)) for e in ids] == pytest.approx(values.tolist())
    assert np.allclose(H.csr().weight[ids], values)


def test_dead_ends_and_the_pruned_forward_stars():
    # a corridor C with offices A and B off it (each leading back only to C), a cul-de-sac X with no exit
    H = Hypergraph()
    ca, ac = H.add_hyperedge(["C"], "A"), H.add_hyperedge(["A"], "C")
    cb, bc = H.add_hyperedge(["C"], "B"), H.add_hyperedge(["B"], "C")
    cx = H.add_hyperedge(["C"], "X")
    cd, dc, de = H.add_hyperedge(["C"], "D"), H.add_hyperedge(["D"], "C"), H.add_hyperedge(["D"], "E")
    assert H.dead_ends() == {"A": "C", "B": "C", "X": NO_EXIT, "E": NO_EXIT}
    live = H.live_out()
    assert sorted(live["C"]) == [cd]  # into A and B only to come back, into X to stop: never on a way through
    assert live["A"] == [ac] and live["B"] == [bc] and sorted(live["D"]) == [dc]
    assert de not in live["D"]  # E is a dead end with no exit
    assert {ca, cb, cx} & set(live["C"]) == set()


def test_bad_hyperedges_are_refused_with_the_value_named():
    H = Hypergraph()
    with pytest.raises(ValueError, match="at least one tail"):
        H.add_hyperedge([], "a")
    with pytest.raises(ValueError, match="head 'a' is also in its tail"):
        H.add_hyperedge(["a"], "a")
    with pytest.raises(ValueError, match="non-negative, got -1"):
        H.add_hyperedge(["a"], "b", -1)
    e = H.add_hyperedge(["a"], "b")
    with pytest.raises(ValueError, match="nan"):
        H.set_weight(e, math.nan)
    with pytest.raises(KeyError, match="no hyperedge 5"):
        H.weight(5)
    with pytest.raises(KeyError, match="not in the hypergraph"):
        H.add_single_tail_hyperedges(["a"], ["zz"])
    with pytest.raises(ValueError, match="one tail, one head"):
        H.add_single_tail_hyperedges(["a", "b"], ["b"])
    H.remove_hyperedge(e)
    with pytest.raises(KeyError, match=f"no hyperedge {e}"):
        H.edge(e)
    with pytest.raises(KeyError):
        H.set_weights([e], [1.0])


def test_many_single_tail_hyperedges_at_once_equal_one_at_a_time():
    pairs = [("a", "b"), ("b", "c"), ("a", "c"), ("c", "a")]
    one, many = Hypergraph(), Hypergraph()
    for v in "abc":
        one.add_node(v)
        many.add_node(v)
    for t, h in pairs:
        one.add_hyperedge([t], h, 2.0, door=t + h)
    ids = many.add_single_tail_hyperedges([t for t, _ in pairs], [h for _, h in pairs], 2.0,
                                          [{"door": t + h} for t, h in pairs])
    assert list(ids) == [0, 1, 2, 3]
    assert list(one.edges()) == list(many.edges())
    assert all(one.in_edges(v) == many.in_edges(v) and one.out_edges(v) == many.out_edges(v) for v in "abc")
    assert "a" in many and "z" not in many
