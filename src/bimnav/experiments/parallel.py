"""Independent runs of the experiments (missions, seeds, operators) on several processes.

``bimnav experiment`` opens :func:`workers` once (a process a core, ``BIMNAV_WORKERS`` to say
otherwise) and every experiment hands its independent runs to :func:`pmap`, which keeps their order:
each run is seeded on its own and reads only its arguments, so the report is the one a single process
writes (``tests/app/test_experiments_parallel.py`` checks it on a small case). A run names its model by
the file it was read from; each process reads a file once (:func:`building`). Outside :func:`workers`
(a test, a library call) :func:`pmap` runs in this process, one run after the other.
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from typing import TypeVar

from bimnav.building import Building

T = TypeVar("T")
R = TypeVar("R")
_pool: ProcessPoolExecutor | None = None
_worker_cpu_s = 0.0  # the processor time the workers spent on runs handed to them


def cpu_s() -> float:
    """The processor time spent so far by this process and, on its behalf, by the workers."""
    return time.process_time() + _worker_cpu_s


def cores() -> int:
    """How many processes :func:`workers` opens by default: ``BIMNAV_WORKERS``, else the cores this
    process may run on (at most 8)."""
    if os.environ.get("BIMNAV_WORKERS"):
        return max(1, int(os.environ["BIMNAV_WORKERS"]))
    return min(8, len(os.sched_getaffinity(0)))


@contextmanager
def workers(count: int | None = None) -> Iterator[int]:
    """Within the block, :func:`pmap` spreads its runs over ``count`` processes (default :func:`cores`;
    1: none, every run here). Yields the count."""
    global _pool
    count = count or cores()
    if count <= 1 or _pool is not None:
        yield 1 if _pool is None else _pool._max_workers  # type: ignore[attr-defined]
        return
    # forked: a worker starts with this process's imports and compiled kernels, not from nothing
    _pool = ProcessPoolExecutor(count, mp_context=multiprocessing.get_context("fork"), initializer=_die_with_parent)
    try:
        yield count
    finally:
        pool, _pool = _pool, None
        pool.shutdown(cancel_futures=True)


def pmap(fn: Callable[[T], R], jobs: Iterable[T], *, label: str = "") -> list[R]:
    """``[fn(job) for job in jobs]``, on the processes of :func:`workers` where it is open (``fn`` and
    the jobs must pickle: a module's function, plain values); ``label``: a line on stderr when the runs
    are done, saying how many and how long they took."""
    from tqdm import tqdm

    jobs = list(jobs)
    started = time.perf_counter()
    with tqdm(total=len(jobs), desc=f"      {label}", unit="run", file=sys.stderr, leave=False,
              disable=not label or not sys.stderr.isatty()) as bar:
        if _pool is None or len(jobs) <= 1:
            results = []
            for job in jobs:
                results.append(fn(job))
                bar.update()
        else:
            global _worker_cpu_s
            futures = [_pool.submit(_timed, fn, job) for job in jobs]
            for future in as_completed(futures):
                _worker_cpu_s += future.result()[1]  # the first run that failed stops the rest
                bar.update()
            results = [future.result()[0] for future in futures]
    if label:
        print(f"      {label}: {len(jobs)} runs in {time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)
    return results


def _die_with_parent() -> None:
    """A worker ends when the process that opened it does (killed by a test's timeout, say), instead of
    running its surveys on as an orphan (Linux's PR_SET_PDEATHSIG; elsewhere nothing)."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _timed(fn: Callable[[T], R], job: T) -> tuple[R, float]:
    started = time.process_time()
    return fn(job), time.process_time() - started


@functools.cache
def building(source: str) -> Building:
    """The model read from ``source``, once per process."""
    from bimnav.ifc import load_building

    return load_building(source)
