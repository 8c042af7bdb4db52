"""What is made from a building opened from the building cache, kept beside it (:mod:`bimnav.building.kept`).

:class:`Beside` knows each building the cache opened or stored in this process by its entry (the digest of its
file's content, the reading options and bimnav's code) and keeps what :func:`bimnav.building.kept.kept` asks it
to in ``beside/`` next to the buildings: one pickle a value, named by a digest of the building's entry, the
value's name, its options and bimnav's code. The building and its parts are written as references and read back
as the live building's own. The :data:`KEEP` most recently used values are kept, up to :data:`KEEP_BYTES` in
all; one that cannot be read or written is made afresh, never failing the caller.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import pickle
import tempfile
import threading
import weakref
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

KEEP = 128  # values, the most recently used …
KEEP_BYTES = 4 * 2 ** 30  # … and bytes on disk (a big site's distance fields are hundreds of MB)


class Beside:
    """The :class:`bimnav.building.kept.Keeper` of the building cache, in ``folder()`` (None: the cache is off)."""

    def __init__(self, folder: Callable[[], Path | None], code: Callable[[], bytes]) -> None:
        self._folder, self._code = folder, code
        self._known: dict[int, tuple[weakref.ref, Path]] = {}
        self._lock = threading.Lock()

    def know(self, building: object, entry: Path) -> None:
        """``building`` is the one kept at ``entry``: what is made from it is kept by that entry's name."""
        def forget(_: weakref.ref, number: int = id(building)) -> None:
            with self._lock:
                self._known.pop(number, None)
        with self._lock:
            self._known[id(building)] = (weakref.ref(building, forget), entry)

    def entry_of(self, building: object) -> Path | None:
        """The building cache's entry ``building`` was opened from or stored in (None: it knows it not)."""
        with self._lock:
            known = self._known.get(id(building))
        return known[1] if known is not None and known[0]() is building else None

    def building_key(self, building: object) -> bytes | None:
        entry = self.entry_of(building)
        return None if entry is None else entry.stem.encode()

    def _path(self, name: str, key: tuple) -> Path | None:
        folder = self._folder()
        if folder is None:
            return None
        try:
            keyed = pickle.dumps((name, key), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # options that cannot be written: not kept
            return None
        digest = hashlib.blake2b(keyed + self._code(), digest_size=20).hexdigest()
        return folder / "beside" / f"{''.join(c if c.isalnum() else '-' for c in name)}-{digest}.pickle"

    def get(self, name: str, key: tuple, building: object | None) -> tuple[bool, Any]:
        path = self._path(name, key)
        if path is None:
            return False, None
        try:
            with path.open("rb") as stream:
                value = _Reader(stream, building).load()
            os.utime(path)  # recently used: kept longer
        except Exception:  # none kept, cut short, another building's parts: made afresh
            return False, None
        return True, value

    def put(self, name: str, key: tuple, value: Any, building: object | None) -> None:
        path = self._path(name, key)
        if path is None:
            return
        part = None
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".", suffix=".part", delete=False) as stream:
                part = Path(stream.name)
                _Writer(stream, building).dump(value)
            os.replace(part, path)
            part = None
            prune(path.parent.glob("*.pickle"), KEEP, KEEP_BYTES)
        except Exception:  # a full disk, a value that cannot be written: not kept
            if part is not None:
                part.unlink(missing_ok=True)


def prune(paths: Iterable[Path], keep: int, keep_bytes: int) -> None:
    """Remove the least recently used of ``paths`` (by modification time) past the ``keep`` most recent or
    ``keep_bytes`` in all; the most recent stays, however large."""
    listed = []
    for path in paths:
        try:
            stat = path.stat()
        except OSError:  # gone meanwhile: another process pruned it
            continue
        listed.append((stat.st_mtime, stat.st_size, path))
    total = 0
    for number, (_, size, path) in enumerate(sorted(listed, reverse=True)):
        total += size
        if number >= keep or (number > 0 and total > keep_bytes):
            path.unlink(missing_ok=True)


def _parts(building: object | None) -> dict[int, tuple[str, int]]:
    """The building's parts (each item of its tuples: storeys, spaces, doors, walls …) by identity."""
    if building is None or not dataclasses.is_dataclass(building):
        return {}
    parts: dict[int, tuple[str, int]] = {}
    for field in dataclasses.fields(building):
        value = getattr(building, field.name)
        if isinstance(value, tuple):
            for number, item in enumerate(value):
                parts.setdefault(id(item), (field.name, number))
    return parts


class _Writer(pickle.Pickler):
    def __init__(self, stream: IO[bytes], building: object | None) -> None:
        super().__init__(stream, protocol=pickle.HIGHEST_PROTOCOL)
        self._building, self._parts = building, _parts(building)

    def persistent_id(self, obj: Any) -> Any:
        if self._building is None:
            return None
        if obj is self._building:
            return ("building",)
        return self._parts.get(id(obj))


class _Reader(pickle.Unpickler):
    def __init__(self, stream: IO[bytes], building: object | None) -> None:
        super().__init__(stream)
        self._building = building

    def persistent_load(self, pid: Any) -> Any:
        if self._building is None:
            raise pickle.UnpicklingError("a value kept with a building, read without one")
        if pid == ("building",):
            return self._building
        field, number = pid
        return getattr(self._building, field)[number]
