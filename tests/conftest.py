"""Shared fixtures: the real models in ../shared/ifc, read once per session, and the demo building."""

from __future__ import annotations

import contextlib
import functools
import io
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if os.environ.get("PYTEST_XDIST_WORKER"):
    # the suite already runs a worker per core: an experiment run by a test (`bimnav experiment`, in a
    # subprocess) keeps its runs in its own process instead of opening a pool of its own per core
    os.environ.setdefault("BIMNAV_WORKERS", "1")
# the buildings read by this run's tests and the commands they start are kept in a cache of the run's
# own (bimnav.ifc.cache), which its workers inherit: never the user's, never one of an earlier run
OWN_CACHE = None
if "BIMNAV_CACHE_DIR" not in os.environ:
    OWN_CACHE = Path(tempfile.mkdtemp(prefix="bimnav-test-cache-"))
    os.environ["BIMNAV_CACHE_DIR"] = str(OWN_CACHE)
HTTP_TIMEOUT_S = 120.0  # a request to a test's server: as long as a loaded machine takes to answer it


def pytest_sessionfinish(session, exitstatus):
    if OWN_CACHE is not None:
        shutil.rmtree(OWN_CACHE, ignore_errors=True)


def pytest_collection_modifyitems(config, items):
    """On pytest-xdist's workers, the end-to-end tests (``slow``) first, in their order, then the rest:
    with the scheduler handing out a test or two at a time (``--maxschedchunk``, scripts/test.sh), the
    long tests are spread over the workers from the start and the run ends on short ones, not on one
    long test that a single worker started last."""
    if hasattr(config, "workerinput"):
        items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(autouse=True)
def _patient_http(monkeypatch):
    """httpx's module-level requests wait for the answer (httpx gives up after 5 s by default, which a
    server planning on a loaded two-core machine can take): tests wait for states, not for the clock.
    A test that gives its own ``timeout`` keeps it. They go through one client a test, made at its first
    request (each module-level request makes a client of its own, and its TLS context: some 15 ms)."""
    import httpx

    client: httpx.Client | None = None

    def request(method: str, url, **options):
        nonlocal client
        if client is None:
            client = httpx.Client(timeout=HTTP_TIMEOUT_S)
        return client.request(method, url, **options)

    for name in ("get", "post", "put", "delete"):
        monkeypatch.setattr(httpx, name, functools.partial(request, name.upper()))
    yield
    if client is not None:
        client.close()
SHARED = ROOT.parent / "shared"
IFC_DIR = SHARED / "ifc"


def until(condition, timeout_s: float = 60.0, every_s: float = 0.05):
    """``condition()``'s first truthy value, polled every ``every_s`` (a state the test waits for, never a
    time); its last falsy value after ``timeout_s``, which only ends a test that would hang: assert it."""
    deadline = time.monotonic() + timeout_s
    while not (value := condition()) and time.monotonic() < deadline:
        time.sleep(every_s)
    return value


def bimnav_cli(*args: object) -> subprocess.CompletedProcess[str]:
    """``bimnav ARGS`` through the command line's own entry point (:func:`bimnav.cli.main`, which
    ``python -m bimnav`` calls) in this process: its exit status and what it printed, as
    :func:`subprocess.run` gives them. A test that checks the process itself (the interpreter starting,
    a signal, a C library's output on the file descriptors) uses :func:`bimnav_process`; the others save
    the interpreter's start, the imports and the kernels' loading (some 2 s a command)."""
    from bimnav.cli import main

    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            status = main([str(a) for a in args])
        except SystemExit as exc:  # argparse's usage errors, as the process would exit
            status = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
    return subprocess.CompletedProcess(["bimnav", *map(str, args)], status, stdout.getvalue(), stderr.getvalue())


def bimnav_process(*args: object, timeout: float = 300, **options) -> subprocess.CompletedProcess[str]:
    """``python -m bimnav ARGS`` in a process of its own (``timeout``: a hang guard, not a rate)."""
    return subprocess.run([sys.executable, "-m", "bimnav", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **options)


def shared_ifc(name: str) -> Path:
    path = IFC_DIR / name
    if not path.exists():
        pytest.fail(f"test data missing: {path} (the shared/ folder must sit beside the project)")
    return path


def catalog_rows() -> dict[str, dict[str, str]]:
    """The 'Measured content' table of shared/ifc/CATALOG.md, by file name: column -> cell."""
    text = (IFC_DIR / "CATALOG.md").read_text(encoding="utf-8")
    section = text.split("## 2. Measured content", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    rows = {}
    for line in lines[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        row = dict(zip(header, cells))
        rows[row["File"].strip("`")] = row
    return rows


def leading_int(cell: str) -> int:
    return int(re.match(r"\s*([\d,]+)", cell).group(1).replace(",", ""))


@pytest.fixture(scope="session")
def load_real():
    """``load_real(name, use_space_boundaries=True)``: a shared model, read once per session."""
    from bimnav.ifc import load_building

    cache = {}

    def load(name: str, use_space_boundaries: bool = True):
        key = (name, use_space_boundaries)
        if key not in cache:
            cache[key] = load_building(shared_ifc(name), use_space_boundaries=use_space_boundaries)
        return cache[key]

    return load


@pytest.fixture(scope="session")
def demo_ifc(tmp_path_factory) -> Path:
    from bimnav.ifc.demo import write_demo_building

    return write_demo_building(tmp_path_factory.mktemp("demo") / "demo.ifc")


@pytest.fixture(scope="session")
def demo_building(demo_ifc):
    from bimnav.ifc import load_building

    return load_building(demo_ifc)


# the tests that start from the demo's two survey runs share one worker (``--dist=loadgroup``), where
# the runs are made once
DEMO_SURVEYS = pytest.mark.xdist_group("demo-surveys")


@pytest.fixture(scope="session")
def demo_survey_runs(demo_building, tmp_path_factory):
    """``copy(folder) -> (site.db, as_built)``: a fresh copy of one site state holding two real surveys of
    the demo, run 1 (seed 0) in its design world and run 2 (seed 1) in its as-built variant (a wall not
    built, an extra partition, a door blocked by pallets), both SUCCEEDED; and the as-built model. Mark
    the test :data:`DEMO_SURVEYS`."""
    import sqlite3

    from bimnav.app.services.survey import SurveyRequest, run_survey
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    folder = tmp_path_factory.mktemp("demo-surveys")
    as_built = load_building(write_demo_building(folder / "asbuilt.ifc", as_built=True))
    made = folder / "site.db"
    for seed, world in enumerate((None, as_built)):
        outcome = run_survey(demo_building, SurveyRequest(world=world, seed=seed, state=made))
        assert (outcome.run, outcome.outcome) == (seed + 1, "SUCCEEDED")

    def copy(where: Path) -> tuple[Path, object]:
        target = where / "site.db"
        with contextlib.closing(sqlite3.connect(made)) as source, contextlib.closing(sqlite3.connect(target)) as to:
            source.backup(to)
        return target, as_built

    return copy


@contextlib.contextmanager
def running_server(building, *, speedup: float = 4.0, site=None, backend=None, policy=None, robots: int = 1):
    """``(base_url, token, session)`` of a real operator server on 127.0.0.1 for ``building`` (on ``site``,
    by default a fresh one; with ``backend``, by default the twin in the building's own world; its gate
    with ``policy``, by default loopback's with the token ``test-token``). With ``robots`` above 1, a fleet
    of that many twins (:class:`bimnav.app.server.fleet.Fleet`), given in place of the session."""
    import uvicorn

    from bimnav.app.server.api import create_app
    from bimnav.app.server.fleet import Fleet
    from bimnav.app.server.listener import Listener
    from bimnav.app.server.session import OperatorSession
    from bimnav.navigation import Site

    if robots > 1:
        fleet = Fleet.twins(site or Site(building), robots, speedup=speedup)
    else:
        fleet = Fleet.of(OperatorSession(site or Site(building), speedup=speedup, backend=backend))
    session = fleet.first
    app = create_app(session, token="test-token", policy=policy, fleet=fleet)
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", **Listener("127.0.0.1", port).uvicorn_options()))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.05)
    assert server.started, "the server did not start"
    fleet.start()
    try:
        yield f"http://127.0.0.1:{port}", app.state.token, session if robots == 1 else fleet
    finally:
        server.should_exit = True
        thread.join(timeout=5)
        fleet.close()


def scans_standing_at(sim, poses, *, dwell_s: float):
    """Stand ``sim``'s robot at each ``(x, y, yaw)`` of ``poses`` for ``dwell_s`` of its clock; yields
    ``(true pose, scan)`` for every new scan."""
    last = -1.0
    for x, y, yaw in poses:
        sim.state.x, sim.state.y, sim.state.yaw = x, y, yaw
        end = sim.time_s + dwell_s
        while sim.time_s < end:
            sim.advance(0.05)
            scan = sim.scan()
            if scan is None or scan.time_s <= last:
                continue
            last = scan.time_s
            yield sim.true_pose(), scan


def record_pallets_before_d04(site, building):
    """Record in ``site`` what the finders would after seeing pallets before the demo's door D04: a new
    element ``new-1`` and the deviation "door found blocked" that rests on it."""
    from shapely.geometry import box

    from bimnav.navigation.deviation_record import DOOR_BLOCKED, Deviation

    door = building.door("D04")
    site.record_new_element("new-1", box(30.4, 21.9, 31.6, 23.1), storey=door.storey, scans=31, poses=10,
                            points=1600, first_s=10.0, last_s=20.0)
    site.record_deviation(Deviation(f"{DOOR_BLOCKED}:{door.id}", DOOR_BLOCKED, door.storey, door.id,
                                    (door.id, *door.spaces), "POINT (31 22.5)", 31.0, 22.5, 0.9,
                                    {"scans": 31, "elements": ["new-1"]}, 10.0, 20.0, "D04: pallets before it"))
    return door


@pytest.fixture
def server(demo_building):
    """A running server on the demo building (robot clock × 4)."""
    with running_server(demo_building) as running:
        yield running


@pytest.fixture(scope="session")
def fleet_server(demo_building):
    """A running server with two simulated robots (r1, r2) on the demo building (robot clock × 4), shared by
    the fleet's API and page tests: each leaves both robots at rest."""
    with running_server(demo_building, robots=2) as running:
        yield running
