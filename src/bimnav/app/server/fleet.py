"""Several robots in one operator server (``bimnav serve --robots N``): each robot is an
:class:`~bimnav.app.server.session.OperatorSession` of its own (runtime, estimate, mission), all on one
:class:`~bimnav.navigation.Site` (what one robot sees, every robot plans with), ticked together by one
control loop that runs the fleet's traffic control between them (:mod:`bimnav.navigation.fleet_traffic`),
the simulated robots each in the others' world (:class:`bimnav.sim.fleet.RobotBodies`).

The robots are named ``r1``, ``r2``, …; the first is the one today's single-robot API drives."""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Mapping
from functools import partial

from bimnav.app.server.fleet_survey import FleetSurveyRun
from bimnav.app.server.robot_ids import robot_ids
from bimnav.app.server.session import OperatorSession, paced
from bimnav.app.services.fleet import KnowTheOthers, agent_radius_m, mission_rooms, storeys_with_rooms, traffic_robot
from bimnav.app.services.robot_backends import RobotBackend, TwinBackend
from bimnav.building import Space
from bimnav.building.robot_spec import RobotSpec
from bimnav.errors import BimnavError, BusyError, NoRouteError, UnknownRobotError
from bimnav.navigation import Localization, MissionState, Site
from bimnav.navigation.dispatch import Bid, cheapest_robot, route_cost_s
from bimnav.navigation.fleet_traffic import TrafficConfig, TrafficControl, fleet_floors
from bimnav.navigation.make_way import take_up
from bimnav.navigation.mission import TERMINAL
from bimnav.sim.fleet import RobotBodies

ANY = "any"  # a mission for the free robot that does it cheapest


class Fleet:
    """The robots of one server by id, in order; :meth:`start` runs their control loop.

    A fleet of one (:meth:`of`) is today's server: its session runs its own loop, with no traffic."""

    def __init__(self, robots: dict[str, OperatorSession], *, traffic: TrafficControl | None = None,
                 bodies: RobotBodies | None = None):
        if not robots:
            raise BimnavError("a fleet needs at least one robot")
        self.robots = robots
        self.traffic, self.bodies = traffic, bodies
        self.first = next(iter(robots.values()))
        self.lock = self.first.lock
        self._others: KnowTheOthers | None = None  # tells each runtime where the other robots are
        self._running = False
        self._thread: threading.Thread | None = None
        self._now_s = 0.0
        self.survey: FleetSurveyRun | None = None  # the survey split across robots going on, or the last
        if traffic is not None:
            for name, session in robots.items():
                session.commanded.append(partial(traffic.forget, name))

    @classmethod
    def of(cls, session: OperatorSession) -> Fleet:
        return cls({"r1": session})

    @classmethod
    def twins(cls, site: Site, count: int, *, backend: Callable[[], RobotBackend] = TwinBackend,
              **options) -> Fleet:
        """``count`` simulated robots on ``site``, ``r1`` to ``rN`` (see :meth:`make`)."""
        if count < 1:
            raise BimnavError(f"--robots must be 1 or more, got {count}")
        return cls.make(site, dict.fromkeys(robot_ids(count), backend), **options)

    @classmethod
    def make(cls, site: Site, backends: Mapping[str, Callable[[], RobotBackend]], *, speedup: float = 1.0,
             localization: str | Localization = Localization.BRIDGE, config: TrafficConfig = TrafficConfig(),
             profiles: Mapping[str, RobotSpec] | None = None, **options) -> Fleet:
        """A robot by id of each backend on ``site``: the first where a single robot starts, the others
        each in a room of its own on that floor (rooms of 4 m² or more where a robot stands off every
        passage), the nearest to the first robot's first. Each robot plans and drives as its profile in
        ``profiles`` (by id; one not there, as the site's robot) on the one site (:meth:`Site.for_robot`).
        ``options`` go to each :class:`OperatorSession`."""
        lock = threading.RLock()
        names = list(backends)
        unknown = sorted(set(profiles or {}) - set(names))
        if unknown:
            raise BimnavError(f"a profile for {', '.join(unknown)}, which is not a robot of this fleet: it has "
                              f"{', '.join(names)}")
        specs = {name: (profiles or {}).get(name, site.robot) for name in names}
        first = OperatorSession(site.for_robot(specs[names[0]]), speedup=speedup, localization=localization,
                                backend=backends[names[0]](), lock=lock, **options)
        sessions = {names[0]: first}
        if len(names) == 1:
            return cls(sessions)
        try:
            start = first.placed
            if not isinstance(start, Space):
                raise BimnavError(f"{site.building.name} has no rooms: a fleet's robots start each in a room")
            floors = fleet_floors(site, storeys_with_rooms(site.building, first.storey), config,
                                  traffic_robot(specs.values()))
            labels = floors.labels[first.storey]
            rooms = sorted((r for r in mission_rooms(first.site, first.storey, labels) if r.id != start.id),
                           key=lambda r: math.dist(r.interior_point, start.interior_point))
            if len(rooms) < len(names) - 1:
                raise BimnavError(f"{len(names)} robots need as many rooms to start in; the storey has "
                                  f"{len(rooms) + 1} fit for them")
            for i, (name, room) in enumerate(zip(names[1:], rooms), start=1):
                sessions[name] = OperatorSession(site.for_robot(specs[name]), start_room=room.id, seed=i, speedup=speedup,
                                                 localization=localization, backend=backends[name](), lock=lock,
                                                 records_mission=False, **options)
        except BaseException:
            for session in sessions.values():
                session.close()
            raise
        runtimes = {name: s.runtime for name, s in sessions.items()}
        traffic = TrafficControl(labels, first.grid, runtimes, config, floors=floors)
        simulated = [s.simulator for s in sessions.values() if s.simulator is not None]
        fleet = cls(sessions, traffic=traffic, bodies=RobotBodies(simulated) if simulated else None)
        fleet._others = KnowTheOthers(traffic, agent_radius_m(specs.values()))
        fleet._others(runtimes)
        return fleet

    def robot(self, robot_id: str) -> OperatorSession:
        """The session of ``robot_id``; :class:`UnknownRobotError` (404) names the fleet's robots."""
        try:
            return self.robots[robot_id]
        except KeyError:
            raise UnknownRobotError(f"no robot {robot_id!r} in this fleet: it has "
                                    f"{', '.join(self.robots)}") from None

    # -- "any" ----------------------------------------------------------------------------------------
    def bids(self, goal: str) -> list[Bid]:
        """Each robot's bid for a mission to the room ``goal``: its travel time from the room its estimate
        puts it in (none where no route its profile can take reaches it), free while idle and heard."""
        out = []
        for name, session in self.robots.items():
            runtime, site = session.runtime, session.site  # each plans as its own profile
            pose = runtime.poses.pose()
            room = runtime.room_at(pose.x_m, pose.y_m)
            cost = None
            if room is not None:
                try:
                    cost = route_cost_s(site.planner.route(room.id, goal, now_s=runtime.now_s()), site.robot)
                except NoRouteError:
                    cost = None
            out.append(Bid(name, cost, free=not session.busy and session.silence is None))
        return out

    def dispatch(self, robot_id: str, goal: str) -> str:
        """The robot that takes a mission to ``goal``: ``robot_id`` itself, or for ``any`` the free robot
        that does it cheapest (:func:`cheapest_robot`); :class:`BusyError` when none is free to."""
        if robot_id != ANY:
            self.robot(robot_id)
            return robot_id
        with self.lock:
            site = self.first.site
            goal = site.building.space(goal).id  # an unknown room: 404 before any robot is asked
            chosen = cheapest_robot(self.bids(goal))
        if chosen is None:
            raise BusyError(f"no robot is free to go to {site.building.space(goal).label}: every one is busy, "
                            "silent, or has no route there")
        return chosen

    # -- the control loop -----------------------------------------------------------------------------
    def start(self) -> None:
        if self.traffic is None and len(self.robots) == 1:
            self.first.start()
            return
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="bimnav-fleet", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)
        for session in self.robots.values():
            session.close()

    def _loop(self) -> None:
        def rate(hz: float) -> None:
            for session in self.robots.values():
                session.loop_rate_hz = hz
        paced(self.step, dt_s=self.first.runtime.dt_s, speedup=self.first.speedup, lock=self.lock,
              running=lambda: self._running, on_rate=rate)

    def step(self, dt_s: float) -> None:
        """One control period: the traffic first, then each robot's tick (its twin steps after it)."""
        if self.traffic is not None:
            self._keep_traffic()
            self.traffic.step(self._now_s)
        for session in self.robots.values():
            session._tick(dt_s)
        if self.survey is not None:
            self.survey.step()
        if self.traffic is not None:
            for name, session in self.robots.items():
                self._take_up(name, session)
        self._now_s += dt_s

    def _keep_traffic(self) -> None:
        """The traffic control keeps the robots on the storeys it has passages for (every storey with
        rooms); one driven to another is let go there. Each runtime knows where the others are."""
        assert self.traffic is not None
        here = {name: s.runtime for name, s in self.robots.items() if s.storey in self.traffic.floors.labels}
        for name in set(self.traffic.runtimes) - set(here):
            self.traffic.forget(name)
            self.traffic.reservations.keep_only(name, ())
        self.traffic.runtimes = here
        if self._others is not None:
            self._others(here)

    def _take_up(self, name: str, session: OperatorSession) -> None:
        """A robot that has stepped aside for another takes its mission up again from there (an operator's
        Stop or new goal meanwhile has let go of it: :meth:`TrafficControl.forget`)."""
        assert self.traffic is not None
        runtime = session.runtime
        if runtime.state in TERMINAL and name in self.traffic.making_way:
            goal = self.traffic.making_way.pop(name)
            if runtime.state != MissionState.CANCELED:
                take_up(runtime, goal, session.site.building)
                session.bump()
