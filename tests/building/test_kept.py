"""bimnav.building.kept: a value is made once per building and options where a keeper knows the building, and
made every time where none is set or it knows the building not."""

from __future__ import annotations

from bimnav.building import kept as kept_module
from bimnav.building.kept import kept, set_keeper


class DictKeeper:
    def __init__(self, known):
        self.known, self.values = known, {}

    def building_key(self, building):
        return self.known.get(id(building))

    def get(self, name, key, building):
        return ((name, key) in self.values), self.values.get((name, key))

    def put(self, name, key, value, building):
        self.values[name, key] = value


def test_a_value_is_made_once_per_known_building_and_options_and_always_otherwise():
    a, b, stranger = object(), object(), object()
    keeper = DictKeeper({id(a): b"a", id(b): b"b"})
    before = set_keeper(keeper)
    try:
        made = []

        def make(value):
            return lambda: (made.append(value), value)[1]
        assert kept("x", a, 1, make("a1")) == "a1" and kept("x", a, 1, make("again")) == "a1"
        assert kept("x", a, 2, make("a2")) == "a2" and kept("x", b, 1, make("b1")) == "b1"
        assert kept("y", a, 1, make("y")) == "y"
        assert kept("x", stranger, 1, make("s")) == "s" and kept("x", stranger, 1, make("s2")) == "s2"
        assert kept("z", None, ("cells", 7), make("c")) == "c" and kept("z", None, ("cells", 7), make("d")) == "c"
        assert kept("w", a, 1, make("small"), worth=lambda v: False) == "small"
        assert kept("w", a, 1, make("made again")) == "made again"
        assert made == ["a1", "a2", "b1", "y", "s", "s2", "c", "small", "made again"]
    finally:
        set_keeper(before)
    set_keeper(None)
    try:
        assert kept("x", a, 1, lambda: "fresh") == "fresh"
    finally:
        set_keeper(before)
    assert kept_module._keeper is before
