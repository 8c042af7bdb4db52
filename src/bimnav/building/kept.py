"""What is made from a building and worth keeping beside it, between processes.

Some work depends on a building and plain options alone: its semantic map, a storey's raster, the twin's world
of a storey, the distance fields of a grid. Every process that opens a big model would make them again (some
5 s of ``bimnav serve``'s start on a 236 MB model). :func:`kept` gives the value kept for them when there is
one, else makes it and keeps it; where it is kept is the :class:`Keeper` set with :func:`set_keeper` (the
building cache, :mod:`bimnav.ifc.cache`, sets one beside its buildings when it is imported). Without one, or for
a building it does not know (one made in memory rather than opened from a file), :func:`kept` makes the value.

A value is kept by the building's key (its file's content, the reading options and bimnav's code), ``name`` and
``options``; so another file, other options or other code make it afresh. The building itself (and its rooms,
doors, walls…) is never written with a value: a value that refers to them gets the live ones back.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, Protocol, TypeVar

T = TypeVar("T")


class Keeper(Protocol):
    def building_key(self, building: object) -> bytes | None:
        """What tells ``building`` apart from every other (None: one this keeper does not know)."""

    def get(self, name: str, key: tuple, building: object | None) -> tuple[bool, Any]:
        """``(True, value)`` kept for ``name`` and ``key``, or ``(False, None)``."""

    def put(self, name: str, key: tuple, value: Any, building: object | None) -> None:
        """Keep ``value`` (never failing: a value that cannot be kept is not)."""


_keeper: Keeper | None = None


def set_keeper(keeper: Keeper | None) -> Keeper | None:
    """Keep values with ``keeper`` from now on (None: keep none); the one before is returned."""
    global _keeper
    before, _keeper = _keeper, keeper
    return before


def kept(name: str, building: object | None, options: Hashable, make: Callable[[], T], *,
         worth: Callable[[T], bool] = lambda value: True) -> T:
    """The value kept for ``building``, ``name`` and ``options`` (plain values: numbers, strings, tuples of
    them, frozen dataclasses), else ``make()``, kept if ``worth`` says so of it. With ``building`` None the
    value depends on ``options`` alone (a digest of a grid's cells, say), which must then say all of it."""
    keeper = _keeper
    if keeper is None:
        return make()
    if building is None:
        key: tuple = (options,)
    else:
        owner = keeper.building_key(building)
        if owner is None:
            return make()
        key = (owner, options)
    hit, value = keeper.get(name, key, building)
    if hit:
        return value
    value = make()
    if worth(value):
        keeper.put(name, key, value, building)
    return value
