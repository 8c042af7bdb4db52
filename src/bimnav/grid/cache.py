"""Arrays made once and shared: what a storey's grid costs to make is paid once per grid alike.

A storey is rasterized, inflated and turned into a likelihood field again and again (each twin, each
mission, each operator session, each test on the same building), and each takes distance transforms
of the whole grid. :class:`ArrayCache` keeps such arrays by what they are made from (a digest of the
cells, the resolution, the radius …); :class:`PerObject` keeps values made from one object (a
building) while it lives. What they hand out is shared: arrays read-only, or copied by the caller. An array
of :data:`KEPT_BYTES` or more is kept between processes too, where the building cache keeps values
(:mod:`bimnav.building.kept`): a big storey's distance fields take seconds to make.
"""

from __future__ import annotations

import hashlib
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

import numpy as np

from bimnav.building.kept import kept

T = TypeVar("T")


class ArrayCache:
    """Arrays (or tuples of arrays) by key, least recently used out past ``max_bytes``. The arrays
    handed out are read-only: they are shared."""

    def __init__(self, max_bytes: int):
        self.max_bytes = max_bytes
        self._items: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, make: Callable[[], Any]) -> Any:
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        made = kept("arrays", None, key, make, worth=_worth_keeping)
        value = tuple(np.asarray(a) for a in made) if isinstance(made, tuple) else np.asarray(made)
        for array in value if isinstance(value, tuple) else (value,):
            array.flags.writeable = False
        with self._lock:
            self._items[key] = value
            while self._nbytes() > self.max_bytes and len(self._items) > 1:
                self._items.popitem(last=False)
        return value

    def _nbytes(self) -> int:
        return sum(sum(a.nbytes for a in v) if isinstance(v, tuple) else v.nbytes for v in self._items.values())

    def clear(self) -> None:
        with self._lock:
            self._items.clear()


class PerObject:
    """Values made from an object (by key), kept while the object lives: the ``per_object`` most
    recently used for each. The object is told by identity, never by value (a building's equality would
    compare every room); a dead object's values go with it."""

    def __init__(self, per_object: int):
        self.per_object = per_object
        self._items: dict[int, tuple[weakref.ref, OrderedDict[Hashable, Any]]] = {}
        self._lock = threading.RLock()  # reentrant: a collection inside get may call _forget

    def get(self, owner: object, key: Hashable, make: Callable[[], T], *,
            keep: Callable[[T], bool] = lambda value: True) -> T:
        """The value for ``owner`` and ``key``, made by ``make`` the first time (and kept if ``keep``
        says so of it: a value too large to hold is made every time)."""
        with self._lock:
            values = self._values(owner)
            if key in values:
                values.move_to_end(key)
                return values[key]
        value = make()
        if not keep(value):
            return value
        with self._lock:
            values = self._values(owner)
            values[key] = value
            while len(values) > self.per_object:
                values.popitem(last=False)
        return value

    def _values(self, owner: object) -> OrderedDict[Hashable, Any]:
        entry = self._items.get(id(owner))
        if entry is None or entry[0]() is not owner:  # new, or another object now has a dead one's id
            ref = weakref.ref(owner, self._forget)
            entry = self._items[id(owner)] = (ref, OrderedDict())
        return entry[1]

    def _forget(self, ref: weakref.ref) -> None:
        with self._lock:
            for key, (held, _) in list(self._items.items()):
                if held is ref:
                    del self._items[key]

    def clear(self) -> None:
        with self._lock:
            self._items.clear()


KEPT_BYTES = 4 * 2 ** 20  # arrays this large are kept between processes too (bimnav.building.kept)


def _worth_keeping(made: Any) -> bool:
    arrays = made if isinstance(made, tuple) else (made,)
    return sum(np.asarray(a).nbytes for a in arrays) >= KEPT_BYTES


def digest(cells: np.ndarray) -> bytes:
    """A digest of a boolean grid, for keys made from its cells."""
    return hashlib.blake2b(np.packbits(cells).tobytes(), digest_size=20).digest()


CACHE = ArrayCache(max_bytes=256 * 2 ** 20)  # planning costs, nearest free cells, likelihood fields
