"""A fleet in the digital twin: several robots on one floor of one site (or on all its storeys, sharing
its lifts), each in the others' world, taking random missions between rooms one after the other while
the traffic control keeps them out of each other's way (:mod:`bimnav.navigation.fleet_traffic`)."""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

from bimnav.app.services.twin import digital_twin, start_pose, twin_site
from bimnav.building import Building, Space
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError, NoRouteError
from bimnav.navigation import Localization, MissionState, Site
from bimnav.navigation.connectivity import floor_components
from bimnav.navigation.fleet_traffic import TrafficConfig, TrafficControl, fleet_floors, floor_passages
from bimnav.navigation.lift_traffic import Floors
from bimnav.navigation.make_way import take_up
from bimnav.navigation.mission import TERMINAL, MissionRuntime
from bimnav.sim.fleet import RobotBodies

MIN_AREA_M2 = 4.0  # the rooms missions go between, as in the missions experiment
AGENT_MARGIN_M = 0.05  # beyond another robot's circumscribed circle: where its estimate may be off
ALL_STOREYS = "all"  # FleetRequest.storey: missions between the rooms of every storey


@dataclass(frozen=True)
class FleetRequest:
    robots: int
    missions: int
    storey: str | None = None  # GlobalId or name; None: the storey with the most rooms; "all": every storey
    seed: int = 0
    localization: Localization = Localization.TRUTH
    robot: RobotSpec = JACKAL
    profiles: tuple[RobotSpec, ...] = ()  # each robot's, r1 first; none: every robot is ``robot``
    max_mission_s: float = 900.0
    traffic: TrafficConfig = field(default_factory=TrafficConfig)
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    starts: tuple[str, ...] = ()  # the robots' rooms; by default drawn from the storey's
    goals: tuple[tuple[str, ...], ...] = ()  # each robot's missions in order; by default drawn at random
    state: Path | None = None  # the site state (SQLite) to read and update; None: one in memory
    clock_offset_s: float = 0.0  # the robots' clocks: the simulated time plus this (the Unix time, with a state)


@dataclass
class FleetReport:
    robots: int
    missions: int = 0
    succeeded: int = 0
    failed: int = 0
    deadlocks: int = 0
    robot_collisions: int = 0
    collisions: int = 0
    sim_time_s: float = 0.0
    passage_waits: int = 0  # how often a robot stood before a passage another held
    made_way: int = 0  # how often a waiting robot stepped aside for one coming out
    lift_rides: int = 0  # how often a robot took a lift
    lift_waits: int = 0  # how often a robot stood waiting for a lift's car another held
    by_stairs: int = 0  # how often a robot that found a lift's car taken went by the stairs instead
    failures: list[dict] = field(default_factory=list)
    runs: list[dict] = field(default_factory=list)  # every mission: robot, from, to, outcome, sim_time_s

    def to_dict(self) -> dict:
        return {"robots": self.robots, "missions": self.missions, "succeeded": self.succeeded, "failed": self.failed,
                "deadlocks": self.deadlocks, "robot_collisions": self.robot_collisions, "collisions": self.collisions,
                "sim_time_s": round(self.sim_time_s, 1), "passage_waits": self.passage_waits, "made_way": self.made_way,
                "lift_rides": self.lift_rides, "lift_waits": self.lift_waits, "by_stairs": self.by_stairs,
                "failures": self.failures, "runs": self.runs}


def fleet_profiles(request: FleetRequest) -> tuple[RobotSpec, ...]:
    """Each robot's profile, r1 first."""
    if not request.profiles:
        return (request.robot,) * request.robots
    if len(request.profiles) != request.robots:
        raise BimnavError(f"{request.robots} robots need as many profiles, got {len(request.profiles)}")
    return request.profiles


def traffic_robot(profiles: Iterable[RobotSpec]) -> RobotSpec:
    """The robot the fleet's passages are drawn for: the widest (a passage too narrow for two of it is one
    whoever meets in it)."""
    return max(profiles, key=lambda p: p.width_m)


def agent_radius_m(profiles: Iterable[RobotSpec]) -> float:
    """How far from where another robot stands its body may reach: the largest circle of the fleet's
    robots, and a margin."""
    return max(p.circumscribed_radius_m for p in profiles) + AGENT_MARGIN_M


def mission_rooms(site: Site, storey: str, labels) -> list[Space]:
    """The rooms of ``storey`` missions go between: 4 m² or more, on the floor most of them share, and
    with the spot a robot stands on in them off every passage (a robot done there stands in no one's way)."""
    grid = site.grid(storey)
    spaces = [s for s in site.building.spaces_on(storey) if s.area_m2 >= MIN_AREA_M2]
    floors = floor_components(site, storey, spaces)
    if not floors:
        raise BimnavError("no room of 4 m² or more on that storey: nothing to send a fleet between")
    main = max(set(floors.values()), key=list(floors.values()).count)
    out = []
    for space in spaces:
        if floors.get(space.id) != main:
            continue
        pose = start_pose(site, grid, space)
        r, c = grid.frame.to_cell(pose.x_m, pose.y_m)
        if not labels[r, c]:
            out.append(space)
    return out


def rooms_across(site: Site, floors: Floors, first: str) -> list[Space]:
    """The rooms of every storey of ``floors`` missions go between (:func:`mission_rooms` on each, with
    the lifts' landings among the passages), those of ``first`` first, and only those the robot can
    reach from them (by the lifts, ramps and stairs it takes)."""
    rooms: list[Space] = []
    for storey, labels in floors.labels.items():
        try:
            rooms += mission_rooms(site, storey, labels)
        except BimnavError:  # no room of 4 m² on that storey
            continue
    if not rooms or rooms[0].storey != first:
        raise BimnavError("no room of 4 m² or more on that storey: nothing to send a fleet between")
    reachable = []
    for room in rooms:
        try:
            site.planner.route(rooms[0].id, room.id)
        except NoRouteError:
            continue
        reachable.append(room)
    return reachable


def storeys_with_rooms(building: Building, first: str) -> list[str]:
    """Every storey with rooms, ``first`` first."""
    return [first] + [s.id for s in building.storeys if s.id != first and any(building.spaces_on(s.id))]


class KnowTheOthers:
    """Another robot's body, for each runtime of a fleet: not remembered as an obstacle, kept clear of
    (by the largest robot's circle, ``radius_m``); each runtime's obstacle memory is told anew when it
    has a new one (each storey has its own)."""

    def __init__(self, traffic: TrafficControl, radius_m: float):
        self.traffic, self.radius_m = traffic, radius_m
        self._told: dict[str, object] = {}

    def __call__(self, runtimes: Mapping[str, MissionRuntime]) -> None:
        for name, runtime in runtimes.items():
            obstacles = runtime.obstacles
            if self._told.get(name) is not obstacles:
                obstacles.agents = partial(self.traffic.others, name, runtime.config.obstacle_memory_m)
                obstacles.agent_radius_m = self.radius_m
                self._told[name] = obstacles


def _storeys_across(building: Building, first: str) -> list[str]:
    """Every storey with rooms, ``first`` first; refused where only one has any."""
    storeys = storeys_with_rooms(building, first)
    if len(storeys) < 2:
        raise BimnavError(f"storey {ALL_STOREYS!r} sends the fleet across storeys, and {building.name} has rooms "
                          "on one storey only: leave the storey out")
    return storeys


def _storey(building: Building, name: str | None) -> str:
    if name is None:
        return max(building.storeys, key=lambda s: len(list(building.spaces_on(s.id)))).id
    for storey in building.storeys:
        if name in (storey.id, storey.name):
            return storey.id
    raise BimnavError(f"no storey called {name!r} in {building.name}: "
                      f"it has {', '.join(s.name for s in building.storeys)}")


class _Missions:
    """Hands each robot its next mission: its given goals in order, or a room drawn at random that no
    other robot stands in or goes to, until ``missions`` have been handed out."""

    def __init__(self, request: FleetRequest, rooms: list[Space], rng: random.Random):
        self.request, self.rooms, self.rng = request, rooms, rng
        self.left = request.missions
        self.given = [list(goals) for goals in request.goals]

    def next_goal(self, index: int, here: str | None, taken: set[str]) -> str | None:
        if self.left <= 0:
            return None
        if self.request.goals:
            if index >= len(self.given) or not self.given[index]:
                return None
            self.left -= 1
            return self.given[index].pop(0)
        free = [r.id for r in self.rooms if r.id != here and r.id not in taken]
        if not free:
            return None
        self.left -= 1
        return self.rng.choice(free)


class FleetRun:
    """The robots of a :class:`FleetRequest` standing in their rooms, ready to :meth:`run`: their twins
    (one shared site, each robot's body in the others' worlds) and the traffic control between them."""

    def __init__(self, building: Building, request: FleetRequest):
        if request.robots < 1 or request.missions < 0:
            raise BimnavError(f"a fleet needs at least one robot and no fewer than 0 missions, got "
                              f"{request.robots} robots and {request.missions} missions")
        self.request = request
        across = request.storey == ALL_STOREYS
        storey = _storey(building, None if across else request.storey)
        storeys = _storeys_across(building, storey) if across else [storey]
        profiles = fleet_profiles(request)
        self.site = twin_site(building, state=request.state, robot=profiles[0], hazards=request.hazards,
                              closed_doors=request.closed_doors)
        try:
            self.grid = self.site.grid(storey)
            widest = traffic_robot(profiles)
            floors = fleet_floors(self.site, storeys, request.traffic, widest) if across else None
            if floors is not None:
                self.labels = floors.labels[storey]
                rooms = rooms_across(self.site, floors, storey)
            else:
                self.labels = floor_passages(self.grid, widest, request.traffic, building.doors)
                rooms = mission_rooms(self.site, storey, self.labels)
            rng = random.Random(request.seed)
            starts = [building.space(s) for s in request.starts] or rng.sample(rooms, min(request.robots, len(rooms)))
            if len(starts) < request.robots:
                raise BimnavError(f"{request.robots} robots need as many rooms to start in; the storey has "
                                  f"{len(starts)} fit for missions")
            self.twins = {f"r{i + 1}": digital_twin(self.site.for_robot(profiles[i]), room, seed=request.seed * 100 + i,
                                                    localization=request.localization,
                                                    clock_offset_s=request.clock_offset_s)
                          for i, room in enumerate(starts[:request.robots])}
        except BaseException:
            self.site.close()
            raise
        self.missions = _Missions(request, rooms, rng)
        self.here: dict[str, str | None] = {name: room.id for name, room in zip(self.twins, starts)}
        self.bodies = RobotBodies([t.simulator for t in self.twins.values()])
        self.runtimes = {name: t.runtime for name, t in self.twins.items()}
        self.traffic = TrafficControl(self.labels, self.grid, self.runtimes, request.traffic, floors=floors)
        self._others = KnowTheOthers(self.traffic, agent_radius_m(profiles))
        self.know_the_others()

    def know_the_others(self) -> None:
        """Each runtime knows where the other robots are (:class:`KnowTheOthers`)."""
        self._others(self.runtimes)

    def run(self, on_progress: Callable[[FleetReport], None] | None = None) -> FleetReport:
        """Tick every robot and the traffic until every mission has ended; then close the site."""
        try:
            return self._run(on_progress)
        finally:
            self.site.close()

    def _run(self, on_progress) -> FleetReport:
        report = FleetReport(robots=len(self.twins))
        going: dict[str, tuple[str, float] | None] = dict.fromkeys(self.twins)
        dt = next(iter(self.runtimes.values())).dt_s
        now = 0.0
        while True:
            for i, (name, runtime) in enumerate(self.runtimes.items()):
                trip = going[name]
                if trip is not None and self._ended(report, name, trip, now):
                    going[name] = trip = None
                    if on_progress is not None:
                        on_progress(report)
                if trip is None:
                    taken = {g[0] for g in going.values() if g is not None} | {
                        h for n, h in self.here.items() if n != name and h is not None}
                    goal = self.missions.next_goal(i, self.here[name], taken)
                    if goal is not None:
                        going[name] = (goal, now)
                        runtime.move(goal)  # no way planned: FAILED at once, and ended at the next tick
            if all(g is None for g in going.values()):
                break
            self.know_the_others()
            self.traffic.step(now)
            for runtime in self.runtimes.values():
                runtime.tick()
            for twin in self.twins.values():
                twin.simulator.advance(dt)
            now += dt
        report.deadlocks = self.traffic.deadlocks
        report.passage_waits, report.made_way = self.traffic.passage_waits, self.traffic.made_way
        report.lift_rides, report.lift_waits = self.traffic.lift_rides, self.traffic.lift_waits
        report.by_stairs = self.traffic.by_stairs
        report.robot_collisions = self.bodies.collisions
        report.collisions = sum(t.simulator.collisions for t in self.twins.values())
        report.sim_time_s = now
        return report

    def _ended(self, report: FleetReport, name: str, trip: tuple[str, float], now: float) -> bool:
        """Whether ``name``'s mission has ended (recorded in ``report``); one that ran too long fails,
        one left to make way goes on."""
        runtime = self.runtimes[name]
        if runtime.state not in TERMINAL and now - trip[1] > self.request.max_mission_s:
            runtime.fail(f"not there after {self.request.max_mission_s:.0f} s")
        if runtime.state in TERMINAL and name in self.traffic.making_way:
            take_up(runtime, self.traffic.making_way.pop(name), self.site.building)
        if runtime.state not in TERMINAL:
            return False
        building = self.site.building
        start = self.here[name]
        row = {"robot": name, "from": building.space(start).label if start else None,
               "to": building.space(trip[0]).label, "outcome": runtime.state.value, "sim_time_s": round(now - trip[1], 1)}
        report.missions += 1
        report.sim_time_s = now
        report.runs.append(row)
        if runtime.state == MissionState.SUCCEEDED:
            report.succeeded += 1
            self.here[name] = trip[0]
        else:
            report.failed += 1
            report.failures.append({"robot": name, "from": row["from"], "to": row["to"], "reason": runtime.reason})
            pose = runtime.poses.pose()
            room = runtime.room_at(pose.x_m, pose.y_m)
            self.here[name] = room.id if room is not None else None
        return True


def simulate_fleet(building: Building, request: FleetRequest,
                   on_progress: Callable[[FleetReport], None] | None = None) -> FleetReport:
    """Run ``request.missions`` missions with ``request.robots`` robots together on one storey; each
    robot takes the next as its last ends. Deterministic under ``request.seed``."""
    return FleetRun(building, request).run(on_progress)
