"""Grids made once and copied: what a later call gets is what a fresh rasterizing makes, and no grid
handed out changes another."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.grid import build_occupancy_grid, occupancy
from bimnav.grid.cache import ArrayCache, PerObject

LAYERS = ("occupied", "unknown", "keepout", "glass_zone", "speed")


def _fresh(building, **options):
    occupancy._RASTERS.clear()
    return build_occupancy_grid(building, **options)


def assert_same_grid(a, b):
    assert a.frame == b.frame and a.storey == b.storey and a.closed_doors == b.closed_doors
    for layer in LAYERS:
        assert np.array_equal(getattr(a, layer), getattr(b, layer)), layer
    assert a.door_cells.keys() == b.door_cells.keys()


def test_a_grid_made_again_is_a_fresh_one_and_changing_one_changes_no_other(demo_building):
    door = demo_building.doors[0].id
    hazard = demo_building.space("HALL CENTRAL").id
    first = build_occupancy_grid(demo_building, hazards=[hazard])
    again = build_occupancy_grid(demo_building, hazards=[hazard])
    assert all(getattr(first, layer) is not getattr(again, layer) for layer in LAYERS)
    assert_same_grid(again, _fresh(demo_building, hazards=[hazard]))
    first.set_door_closed(door)  # in place, as the site closes a door
    first.occupied[:5] = True
    later = build_occupancy_grid(demo_building, hazards=[hazard])
    assert door not in later.closed_doors and not later.occupied[:5].all()
    assert_same_grid(later, again)
    # the options are part of what is kept: closed doors, hazards and the resolution each give their grid
    closed = build_occupancy_grid(demo_building, closed_doors=[door])
    assert_same_grid(closed, _fresh(demo_building, closed_doors=[door]))
    assert not np.array_equal(closed.keepout, later.keepout)
    coarse = build_occupancy_grid(demo_building, resolution_m=0.1)
    assert coarse.frame.resolution_m == 0.1 and coarse.occupied.shape != first.occupied.shape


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
