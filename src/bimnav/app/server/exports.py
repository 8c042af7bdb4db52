"""Files the server builds from the site on request (the findings as BCF, with a snapshot per finding; the
building in 3-D, :mod:`bimnav.app.server.model3d`).

Heavy work, kept from the robot's control loop: the site is only read here (under the session's lock,
briefly); the file is drawn and written in a process of its own at a lower priority
(:class:`RenderProcess`: the drawing would otherwise hold the interpreter's lock for seconds), one at a
time; a file is kept while what it is made of is unchanged; and past a few waiting, a request is refused
(503) rather than queued.
"""

from __future__ import annotations

import multiprocessing
import os
import tempfile
import threading
from collections.abc import Callable, Hashable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fastapi import HTTPException

from bimnav.building import Building

if TYPE_CHECKING:
    from bimnav.ifc.cache import Reopen

WAITING = 4  # requests that may wait for a build in progress
NICENESS = 10  # the render process's, above the server's: the control loop's thread comes first


class Export:
    """``build(job)``'s bytes for ``job()``'s job, built again only when the job's ``key`` changes."""

    def __init__(self, job: Callable[[], Any], build: Callable[[Any], bytes], *, waiting: int = WAITING) -> None:
        self._job, self._build, self._waiting_max = job, build, waiting
        self._building = threading.Lock()  # one build at a time
        self._count = threading.Lock()
        self._waiting = 0
        self._made: tuple[Hashable, bytes] | None = None

    def get(self) -> bytes:
        with self._count:
            if self._waiting >= self._waiting_max:
                raise HTTPException(503, "the server is building this file for other requests: try again shortly",
                                    headers={"Retry-After": "1"})
            self._waiting += 1
        try:
            with self._building:
                job = self._job()
                if self._made is None or self._made[0] != job.key:
                    self._made = (job.key, self._build(job))
                return self._made[1]
        finally:
            with self._count:
                self._waiting -= 1


class RenderClosedError(HTTPException):
    """A render asked for after :meth:`RenderProcess.close`: the server is stopping (503)."""

    def __init__(self) -> None:
        super().__init__(503, "the server is stopping: nothing more is rendered")


class RenderProcess:
    """A process that holds a copy of the building and renders BCF jobs for it (started when first used)."""

    def __init__(self, building: Building) -> None:
        self._building = building
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()
        self._closed = False

    def start(self) -> None:
        """Start the process (its interpreter and imports, a second or two of a core) and have it ready;
        nothing once :meth:`close` was called (a server stopped while its start thread had yet to get here)."""
        try:
            pool = self._ready()
        except RenderClosedError:
            return
        pool.submit(_warm).result()

    def bcf(self, job) -> bytes:
        return self.call(_render_bcf, job)

    def call(self, function: Callable[..., Any], *args: Any) -> Any:
        """``function(*args)`` in the process (a module's function, and what it takes and gives picklable);
        what it raises is raised here."""
        return self._ready().submit(function, *args).result()

    def _ready(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._closed:
                raise RenderClosedError
            if self._pool is None:
                from bimnav.ifc.cache import reopen  # a building from the cache is opened there, not sent

                sent = reopen(self._building) or self._building
                self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=_start, initargs=(sent,))
            return self._pool

    def close(self) -> None:
        """Stop the process (once a job it runs is done) and start none again."""
        with self._lock:
            self._closed = True
            if self._pool is not None:
                self._pool.shutdown(cancel_futures=True)
                self._pool = None


def findings_export(session, renderer: RenderProcess) -> Export:
    """The findings of ``session``'s site as BCF, read under its lock and drawn by ``renderer``."""
    def job():
        from bimnav.app.exports.bcf import bcf_job  # matplotlib: imported at the first download, not at the start

        with session.lock:  # the site read at once; the pictures are drawn with the robot driving on
            return bcf_job(session.site)

    return Export(job, renderer.bcf)


_BUILDING: Building | None = None  # the render process's copy


def _start(building: Building | Reopen) -> None:
    global _BUILDING
    os.nice(NICENESS)
    _BUILDING = building if isinstance(building, Building) else building.open()


def rendered_building() -> Building:
    """The render process's copy of the building (called in that process only)."""
    assert _BUILDING is not None, "called outside the render process"
    return _BUILDING


def _warm() -> None:
    import bimnav.app.exports.bcf  # noqa: F401  # matplotlib, bcf-client


def _render_bcf(job) -> bytes:
    from bimnav.app.exports.bcf import render_bcf

    with tempfile.TemporaryDirectory(prefix="bimnav-bcf-") as folder:
        return render_bcf(Path(folder) / "findings.bcf", rendered_building(), job).read_bytes()
