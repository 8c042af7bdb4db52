"""``bimnav serve`` and ``bimnav demo``: the operator GUI on 127.0.0.1 with the simulated robot, or with a
robot on the ROS 2 wire (``robot="ros2"``, :mod:`bimnav.app.services.robot_backends`)."""

from __future__ import annotations

import gc
import os
import secrets
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING

from bimnav.app import sanitize
from bimnav.app.server.guard import Policy, check_token
from bimnav.app.server.listener import Listener
from bimnav.errors import BimnavError

FAILURE_SHOWN_S = 5.0  # how long a failed start waits for an open page to show it

if TYPE_CHECKING:  # the rest is imported by the start-up thread, once the server listens: seconds of imports
    from bimnav.app.server.fleet import Fleet
    from bimnav.app.server.scheduler import SurveyScheduler
    from bimnav.app.server.starting import Starting
    from bimnav.app.services.robot_backends import Ros2Options
    from bimnav.building import Building
    from bimnav.building.robot_spec import RobotSpec
    from bimnav.navigation import Site, SiteStore


def session_token() -> str:
    """``BIMNAV_TOKEN`` if set (refused if too short to guard a robot, or not URL-safe), else a new one."""
    given = os.environ.get("BIMNAV_TOKEN")
    if not given:
        return secrets.token_urlsafe(24)
    try:
        return check_token(given)
    except ValueError as exc:
        raise BimnavError(f"BIMNAV_TOKEN: {exc}") from None


def scheduled_plans(store: SiteStore, now_s: float) -> list[str]:
    """What ``serve`` says at start-up of the survey plans of its site state: each scheduled one and its next run
    (``due now`` for one whose time passed while no server ran: it starts once, when the robot is free)."""
    from bimnav.app.services.survey_plans import stored_plans

    lines = []
    for plan in stored_plans(store):
        upcoming = plan.due_at()
        if upcoming is None:
            continue
        when = "due now (a run was missed)" if upcoming.timestamp() <= now_s else \
            f"next run {upcoming.isoformat(timespec='minutes')}"
        lines.append(f"survey plan {sanitize.shown(plan.name)} ({plan.schedule}, {plan.timezone}): {when}")
    return lines


def start_plans(scheduler: SurveyScheduler) -> SurveyScheduler:
    """Start the survey plans' thread, saying which plans are scheduled and when they run next."""
    scheduler.start()
    for line in scheduled_plans(scheduler.store, time.time()):
        print(f"bimnav: {line}", flush=True)
    return scheduler


def _warn_if_reachable(listener: Listener) -> None:
    """A warning on stderr when the server listens beyond this machine."""
    if not listener.loopback:
        over = "TLS" if listener.tls_cert else "plain HTTP: anyone on the network can read what passes (give " \
                                               "--tls-cert and --tls-key, or serve behind a reverse proxy)"
        print(f"bimnav: warning: listening on {listener.host}, reachable from the network, over {over}; viewing "
              "needs the token too (docs/security.md)", file=sys.stderr, flush=True)


def check_robots(*, robots: int, backend: str, namespaces: Sequence[str], world: bool) -> None:
    """Refuse robots that do not go together (checked before a model is read, and again by :func:`serve`)."""
    if world and backend != "twin":
        raise BimnavError(f"--world gives the simulated robot its world: it does not go with --robot {backend}")
    if robots > 1 and backend != "twin":
        raise BimnavError(f"--robots {robots} drives simulated robots: with --robot {backend}, give one "
                          "--namespace per robot")
    if len(namespaces) > 1 and backend == "twin":
        raise BimnavError("--namespace names robots on the ROS 2 wire: give --robot ros2 or nav2 with it")


def _fleet(site: Site, *, robots: int, backend: str, ros2: Ros2Options | None, world: Building | None,
           namespaces: Sequence[str] = (), **options) -> Fleet:
    """The robots the server drives: one of ``backend``; ``robots`` twins; or a robot on the wire in each
    of several ``namespaces`` (each with a backend of its own)."""
    from bimnav.app.server.fleet import Fleet
    from bimnav.app.server.robot_ids import robot_id
    from bimnav.app.services.robot_backends import Ros2Options, TwinBackend, robot_backend

    check_robots(robots=robots, backend=backend, namespaces=namespaces, world=world is not None)
    if len(namespaces) > 1:
        wire = ros2 or Ros2Options()
        return Fleet.make(site, {robot_id(ns): partial(robot_backend, backend, ros2=replace(wire, namespace=ns))
                                 for ns in namespaces}, **options)
    driver = TwinBackend(world) if world is not None or robots > 1 else robot_backend(backend, ros2=ros2)
    try:
        return Fleet.twins(site, robots, backend=lambda: driver if robots == 1 else TwinBackend(world), **options)
    except BaseException:
        driver.close()
        raise


@dataclass
class _Started:
    """What the start-up thread made, closed when the server ends; the exception that ended it."""

    closing: list[Callable[[], None]] = field(default_factory=list)
    error: BaseException | None = None
    stopping: bool = False
    lock: threading.Lock = field(default_factory=threading.Lock)

    def keep(self, close: Callable[[], None]) -> None:
        with self.lock:
            self.closing.append(close)
            if self.stopping:  # the server ended while this was being made: nothing will close it later
                self.close()

    def close(self) -> None:
        while self.closing:
            self.closing.pop()()

    def stop(self) -> None:
        """The server ends: close what was made, and what is made from now on as it is made."""
        with self.lock:
            self.stopping = True
            self.close()

    def set_up(self, starting: Starting, server, building, world, options: dict) -> None:
        """Read the building (and ``world``) if they are functions, start the operator app and hand it to
        ``starting``; a failure is shown there (to a page open meanwhile) and ends ``server``."""
        gc.disable()  # the building's objects are many and live for ever: no collection walks them meanwhile
        try:
            read = building() if callable(building) else building
            drives_in = world() if callable(world) else world
            starting.starting(f"starting the robot in {sanitize.shown(read.name)}")
            starting.ready(_operator_app(read, drives_in, self, started_s=starting.started_s, **options))
        except BaseException as exc:  # shown on the page, then raised by serve() once the server has ended
            self.error = exc
            starting.failed(str(exc) if isinstance(exc, BimnavError) else f"{type(exc).__name__}: {exc}")
            if starting.polled.is_set():  # a page is open: it says why before the server goes
                starting.failure_seen.wait(FAILURE_SHOWN_S)
            server.should_exit = True
        finally:
            gc.freeze()  # what was made is out of the collector's sight (see _operator_app)
            gc.enable()


def serve(building: Building | Callable[[], Building], *, listener: Listener = Listener(), token: str | None = None,
          state=None, speedup: float = 1.0,
          localization: str = "bridge", uwb_bias_m: float | None = None, robot: RobotSpec | None = None,
          backend: str = "twin", ros2: Ros2Options | None = None, foxglove_port: int | None = None,
          out_of_service: Sequence[str] = (), allow_handover: bool = False,
          world: Building | Callable[[], Building | None] | None = None,
          robots: int = 1, namespaces: Sequence[str] = (), profiles: Mapping[str, RobotSpec] | None = None,
          name: str | None = None) -> None:
    """Serve the GUI and its API; with ``world`` (the site as built), the twin drives in it while bimnav
    plans on ``building``, and finds what the model lacks and where it is wrong; with ``robots`` above 1,
    that many simulated robots on the one site (:class:`bimnav.app.server.fleet.Fleet`), each of its profile in
    ``profiles`` (by id; one not there is ``robot``). ``uwb_bias_m`` None:
    the simulated tag's (:class:`bimnav.sim.SensorSpec`); ``robot`` None: the Jackal.

    The server listens at once and shows its page, saying what it is doing (:mod:`bimnav.app.server.starting`),
    while a thread reads the building (``building`` and ``world`` may be functions that read them; ``name``
    names it meanwhile) and starts the robot. A failure there ends the server (once a page open meanwhile has
    shown it) and is raised here."""
    import uvicorn

    from bimnav.app.server.starting import Starting

    if foxglove_port is not None:  # the extra checked before anything starts (a process, a thread, the robot)
        from bimnav.app.telemetry.foxglove_live import foxglove_sdk

        foxglove_sdk()
    check_robots(robots=robots, backend=backend, namespaces=namespaces, world=world is not None)
    token = token or session_token()
    policy = Policy(token, hosts=listener.hosts(), view_needs_token=not listener.loopback)
    shown = name or ("" if callable(building) else building.name)
    made = _Started()
    options = dict(state=state, speedup=speedup, localization=localization, uwb_bias_m=uwb_bias_m, robot=robot,
                   backend=backend, ros2=ros2, foxglove_port=foxglove_port, out_of_service=out_of_service,
                   allow_handover=allow_handover, robots=robots, namespaces=namespaces, profiles=profiles, policy=policy,
                   host=listener.host)

    def listening() -> None:
        _warn_if_reachable(listener)
        for url in listener.urls():
            print(f"bimnav: {sanitize.shown(shown)} — open {url}/?token={token}", flush=True)
        threading.Thread(target=made.set_up, args=(starting, server, building, world, options), name="bimnav-start",
                         daemon=True).start()

    starting = Starting(policy, source=sanitize.shown(shown), on_startup=listening, on_shutdown=made.stop)
    server = uvicorn.Server(uvicorn.Config(starting, log_level="warning", **listener.uvicorn_options()))
    try:
        server.run()
    finally:
        made.stop()
    if made.error is not None:
        raise made.error


def _operator_app(building: Building, world: Building | None, made: _Started, *, policy: Policy, host: str,
                  started_s: float,
                  state, speedup: float, localization: str, uwb_bias_m: float | None, robot: RobotSpec | None,
                  backend: str,
                  ros2: Ros2Options | None, foxglove_port: int | None, out_of_service: Sequence[str],
                  allow_handover: bool, robots: int, namespaces: Sequence[str],
                  profiles: Mapping[str, RobotSpec] | None):
    """The operator app on ``building``, its robots started (what it starts kept in ``made``, to close)."""
    from bimnav.app.server.api import create_app
    from bimnav.app.services.twin import start_name
    from bimnav.building.robot_spec import JACKAL
    from bimnav.navigation import Site, SiteStore
    from bimnav.sim import SensorSpec

    if profiles:
        robot = next(iter(profiles.values()))  # the first robot's: the site's
    robot = robot or JACKAL
    uwb_bias_m = SensorSpec.uwb_bias_m if uwb_bias_m is None else uwb_bias_m
    site = Site(building, store=SiteStore(state) if state else None, robot=robot)
    for connection in out_of_service:
        site.set_out_of_service(connection)
    if allow_handover:  # the GUI asks the operator to carry the robot, and waits for Continue
        site.set_handover_allowed(True)
    fleet = _fleet(site, robots=robots, backend=backend, ros2=ros2, world=world, namespaces=namespaces,
                   speedup=speedup, localization=localization, uwb_bias_m=uwb_bias_m, profiles=profiles)
    made.keep(fleet.close)
    session = fleet.first
    app = create_app(session, policy=policy, fleet=fleet, started_s=started_s)
    made.keep(app.state.renderer.close)
    # the process that draws the findings' files, started now rather than at the first download, mid-mission
    threading.Thread(target=app.state.renderer.start, name="bimnav-render-start", daemon=True).start()
    if foxglove_port is not None:  # Foxglove live: map, scan, pose, plan, beacons and the building, over its WebSocket
        from bimnav.app.telemetry.foxglove_live import FoxgloveLive, mission_hook, send_building

        live = FoxgloveLive(foxglove_port, host)
        made.keep(live.close)
        session.watchers.append(mission_hook(live))
        send_building(live, building)
    fleet.start()
    made.keep(start_plans(app.state.scheduler).close)
    if len(fleet.robots) > 1:
        for name, placed in fleet.robots.items():
            print(f"bimnav: robot {sanitize.shown(name)} assumed in {sanitize.shown(start_name(placed.placed))}",
                  flush=True)
    print(f"bimnav: {sanitize.shown(building.name)} ready", flush=True)
    if foxglove_port is not None:
        print(f"bimnav: Foxglove live at {live.url}", flush=True)
    # the building, its grids and the session are made: frozen out of the collector's sight by the caller, so
    # that a full collection (set off by a burst of connections) does not hold the interpreter, and stop the
    # control loop, for 150 ms or more while it walks them
    return app
