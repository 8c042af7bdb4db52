"""Models read once: a building read from an IFC file is kept on disk and opens again without reading.

Reading a real model takes seconds (Office_A, 4 MB, some 2.5 s; a large project minutes), and a site
engineer opens the same model with every command. Each building read is kept, keyed by

- the file's content (a BLAKE2 digest of its bytes, less the header's ``FILE_NAME``, whose time stamp
  changes with every save of the same model: the reader reads nothing from it), not its name: the same
  bytes under another name, path or link are the same building (opened, it says where it came from). The
  digest of a file is recorded with its inode, size and times, and read from that record while they are
  unchanged (:func:`content_digest` says why that is safe): a 200 MB model is not read again to know it;
- the reading options (space boundaries, derived rooms);
- the code that read it: bimnav's version, a digest of bimnav's own sources, IfcOpenShell's and
  Python's versions.

An edited model, other options or another bimnav read the file afresh. The cache lives in
``$BIMNAV_CACHE_DIR``, else ``$XDG_CACHE_HOME/bimnav``, else ``~/.cache/bimnav``; ``BIMNAV_CACHE_DIR=off``
turns it off. The most recently used :data:`KEEP` buildings are kept, up to :data:`KEEP_BYTES` on
disk. What is made from a building opened or stored here (its semantic map, a storey's raster, the twin's
world) is kept beside it (:mod:`bimnav.ifc.beside`). An entry that cannot be read (cut short, from another
Python) is read afresh and written again, the building read saying so in its warnings, and a cache that cannot
be written to is passed by: the
cache never fails a load.
"""

from __future__ import annotations

import functools
import gc
import hashlib
import os
import pickle
import re
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TypeVar

from bimnav._version import __version__
from bimnav.building import Building
from bimnav.building.kept import set_keeper
from bimnav.errors import BimnavError
from bimnav.ifc.beside import Beside, prune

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
        content = content_digest(path, folder / "files")
    except OSError:
        return None
    digest = hashlib.blake2b(digest_size=20)
    for part in (content, repr(options).encode(), _code()):
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)
    return folder / "buildings" / f"{digest.hexdigest()}.building"


def content_digest(path: Path, records: Path | None = None) -> bytes:
    """The digest of ``path``'s bytes less the header's ``FILE_NAME``; with ``records`` (a folder), taken from
    the record of its last digest when the file has not changed since, and recorded when it was worked out.

    A record holds the file's device, inode, size, modification and change times (ns) when its digest was
    worked out, and is used only while all five are the same. Any write to the file, and any setting of its
    times (``touch``, a copy that keeps them), sets its change time to the clock's now, which no program can
    set back; a file replaced (a save, ``mv``) is another inode. A record is written only when the file did
    not change while it was read (the same five before and after) and last changed :data:`SETTLED_S` or more
    before: a change in the same tick of the file system's clock as the one recorded (its timestamps are
    coarser than a nanosecond) would leave the times as they were, and cannot come that late. So a record
    stands for the bytes it was made from, unless the system's clock is set back past the file's last change."""
    before = os.stat(path)
    stamp = _stamp(before)
    named = hashlib.blake2b(os.fsencode(os.path.realpath(path)), digest_size=16).hexdigest()
    record = None if records is None else records / named
    if record is not None:
        try:
            *kept, digest = record.read_text(encoding="ascii").split()
            if tuple(int(v) for v in kept) == stamp:
                return bytes.fromhex(digest)
        except (OSError, ValueError):
            pass
    made = _content_digest(path)
    settled = time.time_ns() - max(before.st_mtime_ns, before.st_ctime_ns) >= SETTLED_S * 1e9
    if record is not None and settled and _stamp(os.stat(path)) == stamp:
        _write_record(record, " ".join(map(str, stamp)) + " " + made.hex())
    return made


SETTLED_S = 2.0  # a file changed this long before its digest is recorded; sooner, the record waits for a later read
RECORDS = 256  # the records of files' digests kept, the most recently written


def _stamp(status: os.stat_result) -> tuple[int, ...]:
    return status.st_dev, status.st_ino, status.st_size, status.st_mtime_ns, status.st_ctime_ns


def _content_digest(path: Path) -> bytes:
    """BLAKE2 of the header less ``FILE_NAME`` (whose time stamp changes with every save of the same model: the
    reader reads nothing from it), ``ENDSEC;`` and the rest, each with its length; read in chunks."""
    digest = hashlib.blake2b(digest_size=20)
    size = path.stat().st_size
    with path.open("rb") as stream:
        first = stream.read(_CHUNK)
        while b"ENDSEC;" not in first and len(first) < size:  # a header longer than a chunk
            more = stream.read(_CHUNK)
            if not more:
                break
            first += more
        head, sep, data = first.partition(b"ENDSEC;")
        for part in (_FILE_NAME.sub(b"", head), sep):
            digest.update(len(part).to_bytes(8, "little"))
            digest.update(part)
        digest.update((size - len(head) - len(sep)).to_bytes(8, "little"))
        digest.update(data)
        while chunk := stream.read(_CHUNK):  # hashlib lets go of the interpreter on a chunk this big
            digest.update(chunk)
    return digest.digest()


_CHUNK = 8 * 2 ** 20


def _write_record(record: Path, text: str) -> None:
    part = None
    try:
        record.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=record.parent, prefix=".", suffix=".part", delete=False,
                                         encoding="ascii") as stream:
            part = Path(stream.name)
            stream.write(text)
        os.replace(part, record)
        part = None
        kept = sorted(((p.stat().st_mtime, p) for p in record.parent.iterdir() if not p.name.startswith(".")),
                      reverse=True)
        for _, old in kept[RECORDS:]:
            old.unlink(missing_ok=True)
    except OSError:  # a full disk, a folder in the way: the next read works the digest out again
        if part is not None:
            part.unlink(missing_ok=True)


def load(entry: Path, path: Path, notes: list[str] | None = None) -> Building | None:
    """The building kept at ``entry`` (see :func:`entry`) as read from ``path`` (its source, and its name
    where the model gives none: the file's); None when none is kept, or it cannot be read: then a line
    saying what is wrong with it is added to ``notes``."""
    collecting = gc.isenabled()
    gc.disable()  # the collector would walk the millions of objects being made, again and again (half the time)
    try:
        with entry.open("rb") as stream:
            kept = pickle.load(stream)
    except FileNotFoundError:  # none kept
        return None
    except Exception as exc:  # cut short, written by another Python: read afresh
        _unreadable(notes, entry, f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__)
        return None
    finally:
        if collecting:
            gc.enable()
    if not (isinstance(kept, tuple) and len(kept) == 2 and isinstance(kept[0], Building)):
        _unreadable(notes, entry, "it holds no building")
        return None
    building, named_by_file = kept
    try:
        os.utime(entry)  # recently used: kept longer
    except OSError:
        pass
    opened = replace(building, source=str(path), name=path.stem if named_by_file else building.name)
    BESIDE.know(opened, entry)
    return opened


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
        BESIDE.know(building, entry)
        prune(entry.parent.glob("*.building"), KEEP, KEEP_BYTES)  # the one just written stays
    except Exception:  # a full disk, a folder in the way, another process pruning: the building is not kept
        if part is not None:
            part.unlink(missing_ok=True)


def derived(name: str, inputs: tuple, compute: Callable[[], T]) -> T:
    """What ``compute`` makes of ``inputs`` (a building, a robot: what it depends on, picklable), kept
    beside the buildings: a command that works the same thing out of the same building again (``inspect``'s
    islands, some 1.5 s on Office_A) reads it instead. Keyed by the inputs' pickled bytes (a building's
    content, :func:`_by_content`), ``name`` and bimnav's code; the :data:`KEEP` most recently used are kept, up
    to :data:`KEEP_BYTES`. With the cache off, or an entry that cannot be read or written, it is worked out afresh."""
    folder = cache_dir()
    if folder is None:
        return compute()
    keyed = tuple(_by_content(part) if isinstance(part, Building) else part for part in inputs)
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


def _by_content(building: Building) -> object:
    """A building as a key, by its content, not by the file it was opened from (the same bytes under another
    name): the name of the entry it was opened from or stored in (a digest of its file's content, its reading
    options and bimnav's code), else the building itself (pickled: seconds on a model of hundreds of MB)."""
    entry = BESIDE.entry_of(building)
    return ("entry", entry.stem) if entry is not None else replace(building, source="")


def _keep(path: Path, value: Any) -> None:
    part = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".", suffix=".part", delete=False) as stream:
            part = Path(stream.name)
            pickle.dump(value, stream, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(part, path)
        part = None
        prune(path.parent.glob("*.pickle"), KEEP, KEEP_BYTES)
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


@dataclass(frozen=True)
class Reopen:
    """The building kept at ``entry`` as opened from ``source``, for another process to open (:meth:`open`) rather
    than be sent: a big model's building takes seconds to pickle, the entry a moment to read."""

    entry: str
    source: str

    def open(self) -> Building:
        opened = load(Path(self.entry), Path(self.source))
        if opened is None:
            raise BimnavError(f"{self.source}: its copy in bimnav's cache ({self.entry}) is gone or cannot be read")
        return opened


def reopen(building: Building) -> Reopen | None:
    """How another process opens ``building`` from the cache (None: it was not opened from it, nor stored in it)."""
    entry = BESIDE.entry_of(building)
    return None if entry is None or not building.source else Reopen(str(entry), building.source)


BESIDE = Beside(cache_dir, _code)  # what is made from the buildings kept here, kept beside them
set_keeper(BESIDE)
