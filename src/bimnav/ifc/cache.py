"""Models read once: a building read from an IFC file is kept on disk and opens again without reading.

Reading a real model takes seconds (Office_A, 4 MB, some 2.5 s; a large project minutes), and a site
engineer opens the same model with every command. Each building read is kept, keyed by

- the file's content (a BLAKE2 digest of its bytes, less the header's ``FILE_NAME``, whose time stamp
  changes with every save of the same model: the reader reads nothing from it), not its name: the same
  bytes under another name, path or link are the same building (opened, it says where it came from);
- the reading options (space boundaries, derived rooms);
- the code that read it: bimnav's version, a digest of bimnav's own sources, IfcOpenShell's and
  Python's versions.

An edited model, other options or another bimnav read the file afresh. The cache lives in
``$BIMNAV_CACHE_DIR``, else ``$XDG_CACHE_HOME/bimnav``, else ``~/.cache/bimnav``; ``BIMNAV_CACHE_DIR=off``
turns it off. The most recently used :data:`KEEP` buildings are kept, up to :data:`KEEP_BYTES` on
disk. An entry that cannot be read (cut short, from another Python) is read afresh and written again,
the building read saying so in its warnings, and a cache that cannot be written to is passed by: the
cache never fails a load.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import re
import sys
import tempfile
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any, TypeVar

from bimnav._version import __version__
from bimnav.building import Building

T = TypeVar("T")
KEEP = 32  # buildings (and as many results made from them) …
KEEP_BYTES = 2 * 2 ** 30  # … and bytes on disk, the most recently used first
_FILE_NAME = re.compile(rb"FILE_NAME\s*\(.*?\)\s*;", re.DOTALL)


def cache_dir() -> Path | None:
    """Where buildings are kept; None when the cache is off."""
    chosen = os.environ.get("BIMNAV_CACHE_DIR")
    if chosen is not None:
        return None if chosen.strip().lower() in ("", "off", "0", "no") else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "bimnav"


def entry(path: Path, options: tuple) -> Path | None:
    """Where the building read from ``path`` as it is now, with ``options``, is kept; None when the
    cache is off or the file cannot be read (the reader then says what is wrong with it)."""
    folder = cache_dir()
    if folder is None:
        return None
    try:
        content = path.read_bytes()
    except OSError:
        return None
    head, sep, data = content.partition(b"ENDSEC;")
    digest = hashlib.blake2b(digest_size=20)
    for part in (_FILE_NAME.sub(b"", head), sep, data, repr(options).encode(), _code()):
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)
    return folder / "buildings" / f"{digest.hexdigest()}.building"


def load(entry: Path, path: Path, notes: list[str] | None = None) -> Building | None:
    """The building kept at ``entry`` (see :func:`entry`) as read from ``path`` (its source, and its name
    where the model gives none: the file's); None when none is kept, or it cannot be read: then a line
    saying what is wrong with it is added to ``notes``."""
    try:
        with entry.open("rb") as stream:
            kept = pickle.load(stream)
    except FileNotFoundError:  # none kept
        return None
    except Exception as exc:  # cut short, written by another Python: read afresh
        _unreadable(notes, entry, f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__)
        return None
    if not (isinstance(kept, tuple) and len(kept) == 2 and isinstance(kept[0], Building)):
        _unreadable(notes, entry, "it holds no building")
        return None
    building, named_by_file = kept
    try:
        os.utime(entry)  # recently used: kept longer
    except OSError:
        pass
    return replace(building, source=str(path), name=path.stem if named_by_file else building.name)


def _unreadable(notes: list[str] | None, entry: Path, reason: str) -> None:
    if notes is not None:
        notes.append(f"the copy of this model in bimnav's cache cannot be read ({entry}: {reason}); "
                     "the model was read afresh")


def store(entry: Path, building: Building, *, named_by_file: bool = False) -> None:
    """Keep ``building`` at ``entry`` (``named_by_file``: its name is its file's, the model giving none);
    the least recently used past :data:`KEEP` or :data:`KEEP_BYTES` go."""
    part = None
    try:
        entry.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=entry.parent, prefix=".", suffix=".part", delete=False) as stream:
            part = Path(stream.name)
            pickle.dump((building, named_by_file), stream, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(part, entry)  # whole or not at all, whoever reads it meanwhile
        part = None
        kept = sorted(((p.stat().st_mtime, p.stat().st_size, p) for p in entry.parent.glob("*.building")),
                      reverse=True)
        total = 0
        for number, (_, size, old) in enumerate(kept):
            total += size
            if number >= KEEP or (number > 0 and total > KEEP_BYTES):  # the one just written stays
                old.unlink(missing_ok=True)
    except Exception:  # a full disk, a folder in the way, another process pruning: the building is not kept
        if part is not None:
            part.unlink(missing_ok=True)


def derived(name: str, inputs: tuple, compute: Callable[[], T]) -> T:
    """What ``compute`` makes of ``inputs`` (a building, a robot: what it depends on, picklable), kept
    beside the buildings: a command that works the same thing out of the same building again (``inspect``'s
    islands, some 1.5 s on Office_A) reads it instead. Keyed by the inputs' pickled bytes (a building's
    content, less the file it was opened from), ``name`` and bimnav's code; the :data:`KEEP` most recently used are
    kept. With the cache off, or an entry that cannot be read or written, it is worked out afresh."""
    folder = cache_dir()
    if folder is None:
        return compute()
    # a building by its content: not by the file it was opened from (the same bytes under another name)
    keyed = tuple(replace(part, source="") if isinstance(part, Building) else part for part in inputs)
    try:
        key = pickle.dumps((name, keyed), protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # inputs that cannot be keys: made afresh
        return compute()
    path = folder / "derived" / f"{name}-{hashlib.blake2b(key + _code(), digest_size=20).hexdigest()}.pickle"
    try:
        with path.open("rb") as stream:
            value = pickle.load(stream)
        os.utime(path)
        return value
    except Exception:  # none kept, or cut short: made afresh
        pass
    value = compute()
    _keep(path, value)
    return value


def _keep(path: Path, value: Any) -> None:
    part = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".", suffix=".part", delete=False) as stream:
            part = Path(stream.name)
            pickle.dump(value, stream, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(part, path)
        part = None
        kept = sorted(((p.stat().st_mtime, p) for p in path.parent.glob("*.pickle")), reverse=True)
        for _, old in kept[KEEP:]:
            old.unlink(missing_ok=True)
    except Exception:  # a full disk, a folder in the way: not kept
        if part is not None:
            part.unlink(missing_ok=True)


def _ifcopenshell_version() -> str:
    """IfcOpenShell's version as installed, read without importing it (a second's import)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ifcopenshell")
    except PackageNotFoundError:
        import ifcopenshell

        return ifcopenshell.version


@functools.cache
def _code() -> bytes:
    """bimnav's version and sources, IfcOpenShell's and Python's versions: what the reading depends on."""
    digest = hashlib.blake2b(digest_size=20)
    digest.update(f"{__version__} {_ifcopenshell_version()} {sys.version}".encode())
    package = Path(__file__).resolve().parents[1]
    for source in sorted(package.rglob("*.py")):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.digest()
