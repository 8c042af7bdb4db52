"""The shared array caches: least recently used out past a byte limit (checked against a plain model of
one), values kept per object while it lives, arrays handed out read-only."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
import pytest

from bimnav.grid.cache import ArrayCache, PerObject, digest


def test_per_object_values_go_with_their_object_and_never_pass_to_another():
    class Owner:
        pass

    cache = PerObject(per_object=2)
    made = []

    def make(value):
        made.append(value)
        return value

    a = Owner()
    assert cache.get(a, "k", lambda: make(1)) == 1 and cache.get(a, "k", lambda: make(2)) == 1
    assert made == [1]
    cache.get(a, "j", lambda: make(3))
    cache.get(a, "i", lambda: make(4))  # past two values: the least recently used goes
    assert cache.get(a, "k", lambda: make(5)) == 5
    ids = set()
    for _ in range(50):  # new objects often take a dead one's id: none sees the dead one's values
        b = Owner()
        ids.add(id(b))
        assert cache.get(b, "k", lambda: make("b")) == "b"
        del b  # gone at once (no cycle)
    assert len(ids) < 50  # ids were taken again
    assert cache.get(Owner(), "big", lambda: make(6), keep=lambda v: False) == 6
    assert not any(entry[0]() is None for entry in cache._items.values())  # the dead ones' entries are gone


def test_shared_arrays_are_read_only():
    cache = ArrayCache(max_bytes=1000)
    one, two = cache.get("pair", lambda: (np.zeros(3), np.ones(3)))
    with pytest.raises(ValueError):
        one[0] = 1.0
    assert cache.get("pair", lambda: pytest.fail("made twice"))[1] is two
    cache.get("big", lambda: np.zeros(200))  # 1,600 bytes: the pair goes, the one item past the limit stays
    assert cache.get("pair", lambda: (np.full(3, 7.0), np.ones(3)))[0][0] == 7.0


@pytest.mark.parametrize("seed", range(5))
def test_array_cache_keeps_what_a_plain_lru_model_keeps(seed):
    rng = np.random.default_rng(seed)
    limit = 800
    cache, model = ArrayCache(max_bytes=limit), OrderedDict()
    for _ in range(300):
        key = int(rng.integers(12))
        size = int(rng.integers(1, 40))  # float64: 8 bytes each
        made: list[int] = []

        def make(key=key, size=size, made=made):
            made.append(key)
            return np.full(size, float(key))

        value = cache.get(key, make)
        hit = key in model
        assert (not made) == hit, key  # made only when the model does not hold it
        if hit:
            model.move_to_end(key)
        else:
            model[key] = len(value) * 8
            while sum(model.values()) > limit and len(model) > 1:
                model.popitem(last=False)
        assert value[0] == key
        assert list(cache._items) == list(model)


def test_digest_tells_grids_apart_by_their_cells():
    rng = np.random.default_rng(3)
    cells = rng.random((40, 50)) < 0.5
    assert digest(cells) == digest(cells.copy())
    flipped = cells.copy()
    flipped[17, 23] = ~flipped[17, 23]
    assert digest(flipped) != digest(cells)
    assert len(digest(cells)) == 20
