"""``bimnav serve`` and ``bimnav demo``: the operator GUI on 127.0.0.1 with the simulated robot, or with a
robot on the ROS 2 wire (``robot="ros2"``, :mod:`bimnav.app.services.robot_backends`)."""

from __future__ import annotations

import gc
import os
import secrets
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import replace
from functools import partial
from typing import TYPE_CHECKING

from bimnav.app import sanitize
from bimnav.app.server.guard import Policy, check_token
from bimnav.app.server.listener import Listener
from bimnav.app.server.scheduler import SurveyScheduler
from bimnav.app.services.robot_backends import Ros2Options, TwinBackend, robot_backend
from bimnav.app.services.twin import start_name
from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError
from bimnav.navigation import Site, SiteStore
from bimnav.sim import SensorSpec

if TYPE_CHECKING:
    from bimnav.app.server.fleet import Fleet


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
    from bimnav.app.server.fleet import Fleet, robot_id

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


def serve(building: Building, *, listener: Listener = Listener(), token: str | None = None, state=None,
          speedup: float = 1.0,
          localization: str = "bridge", uwb_bias_m: float = SensorSpec.uwb_bias_m, robot: RobotSpec = JACKAL,
          backend: str = "twin", ros2: Ros2Options | None = None, foxglove_port: int | None = None,
          out_of_service: Sequence[str] = (), allow_handover: bool = False, world: Building | None = None,
          robots: int = 1, namespaces: Sequence[str] = (), profiles: Mapping[str, RobotSpec] | None = None) -> None:
    """Serve the GUI and its API; with ``world`` (the site as built), the twin drives in it while bimnav
    plans on ``building``, and finds what the model lacks and where it is wrong; with ``robots`` above 1,
    that many simulated robots on the one site (:class:`bimnav.app.server.fleet.Fleet`), each of its profile in
    ``profiles`` (by id; one not there is ``robot``)."""
    import uvicorn

    from bimnav.app.server.api import create_app

    if foxglove_port is not None:  # the extra checked before anything starts (a process, a thread, the robot)
        from bimnav.app.telemetry.foxglove_live import FoxgloveLive, foxglove_sdk, mission_hook, send_building

        foxglove_sdk()
    token = token or session_token()
    if profiles:
        robot = next(iter(profiles.values()))  # the first robot's: the site's
    site = Site(building, store=SiteStore(state) if state else None, robot=robot)
    for connection in out_of_service:
        site.set_out_of_service(connection)
    if allow_handover:  # the GUI asks the operator to carry the robot, and waits for Continue
        site.set_handover_allowed(True)
    fleet = _fleet(site, robots=robots, backend=backend, ros2=ros2, world=world, namespaces=namespaces,
                   speedup=speedup, localization=localization, uwb_bias_m=uwb_bias_m, profiles=profiles)
    session = fleet.first
    app = create_app(session, policy=Policy(token, hosts=listener.hosts(), view_needs_token=not listener.loopback),
                     fleet=fleet)
    # the process that draws the findings' files, started now rather than at the first download, mid-mission
    threading.Thread(target=app.state.renderer.start, name="bimnav-render-start", daemon=True).start()
    live = None
    if foxglove_port is not None:  # Foxglove live: map, scan, pose, plan, beacons and the building, over its WebSocket
        live = FoxgloveLive(foxglove_port, listener.host)
        session.watchers.append(mission_hook(live))
        send_building(live, building)
    fleet.start()
    scheduler = start_plans(app.state.scheduler)
    _warn_if_reachable(listener)
    if len(fleet.robots) > 1:
        for name, placed in fleet.robots.items():
            print(f"bimnav: robot {sanitize.shown(name)} assumed in {sanitize.shown(start_name(placed.placed))}",
                  flush=True)
    for url in listener.urls():
        print(f"bimnav: {sanitize.shown(building.name)} — open {url}/?token={token}", flush=True)
    if live is not None:
        print(f"bimnav: Foxglove live at {live.url}", flush=True)
    # the building, its grids and the session are made: out of the collector's sight from now on, so that a
    # full collection (set off by a burst of connections) does not hold the interpreter, and stop the control
    # loop, for 150 ms or more while it walks them
    gc.freeze()
    try:
        uvicorn.run(app, log_level="warning", **listener.uvicorn_options())
    finally:
        scheduler.close()
        fleet.close()
        if live is not None:
            live.close()
