"""A fleet in the digital twin: several robots on one floor of one site, each in the others' world,
taking random missions between rooms one after the other while the traffic control keeps them out of
each other's way (:mod:`bimnav.navigation.fleet_traffic`)."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field

from bimnav.app.services.twin import Twin, digital_twin, start_pose, twin_site
from bimnav.building import Building, Space
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError
from bimnav.navigation import Localization, MissionState, Site
from bimnav.navigation.connectivity import floor_components
from bimnav.navigation.fleet_traffic import TrafficConfig, TrafficControl, floor_passages
from bimnav.navigation.mission import TERMINAL
from bimnav.sim.fleet import RobotBodies

MIN_AREA_M2 = 4.0  # the rooms missions go between, as in the missions experiment
AGENT_MARGIN_M = 0.05  # beyond another robot's circumscribed circle: where its estimate may be off


@dataclass(frozen=True)
class FleetRequest:
    robots: int
    missions: int
    storey: str | None = None  # GlobalId or name; None: the storey with the most rooms
    seed: int = 0
    localization: Localization = Localization.TRUTH
    robot: RobotSpec = JACKAL
    max_mission_s: float = 900.0
    traffic: TrafficConfig = field(default_factory=TrafficConfig)
    hazards: tuple[str, ...] = ()
    closed_doors: tuple[str, ...] = ()
    starts: tuple[str, ...] = ()  # the robots' rooms; by default drawn from the storey's
    goals: tuple[tuple[str, ...], ...] = ()  # each robot's missions in order; by default drawn at random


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
    failures: list[dict] = field(default_factory=list)
    runs: list[dict] = field(default_factory=list)  # every mission: robot, from, to, outcome, sim_time_s

    def to_dict(self) -> dict:
        return {"robots": self.robots, "missions": self.missions, "succeeded": self.succeeded, "failed": self.failed,
                "deadlocks": self.deadlocks, "robot_collisions": self.robot_collisions, "collisions": self.collisions,
                "sim_time_s": round(self.sim_time_s, 1), "failures": self.failures, "runs": self.runs}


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


def _storey(building: Building, name: str | None) -> str:
    if name is None:
        return max(building.storeys, key=lambda s: len(building.spaces_on(s.id))).id
    for storey in building.storeys:
        if name in (storey.id, storey.name):
            return storey.id
    raise BimnavError(f"no storey called {name!r} in {building.name}: "
                      f"it has {', '.join(s.name for s in building.storeys)}")


class _Missions:
    """Hands each robot its next mission: the given goals in order, or a room drawn at random that no
    other robot stands in or goes to."""

    def __init__(self, request: FleetRequest, rooms: list[Space], rng: random.Random):
        self.request, self.rooms, self.rng = request, rooms, rng
        self.left = request.missions

    def next_goal(self, index: int, here: str, taken: set[str]) -> str | None:
        if self.left <= 0:
            return None
        if self.request.goals:
            goals = self.request.goals[index] if index < len(self.request.goals) else ()
            done = self.request.missions - self.left  # goals given: the missions are theirs, in turn
            if not goals:
                return None
            self.left -= 1
            return goals[done % len(goals)]
        free = [r.id for r in self.rooms if r.id != here and r.id not in taken]
        if not free:
            return None
        self.left -= 1
        return self.rng.choice(free)


def simulate_fleet(building: Building, request: FleetRequest,
                   on_progress: Callable[[FleetReport], None] | None = None) -> FleetReport:
    """Run ``request.missions`` missions with ``request.robots`` robots together on one storey; each
    robot takes the next as its last ends. Deterministic under ``request.seed``."""
    if request.robots < 1 or request.missions < 0:
        raise BimnavError(f"a fleet needs at least one robot and no fewer than 0 missions, got "
                          f"{request.robots} robots and {request.missions} missions")
    storey = _storey(building, request.storey)
    site = twin_site(building, state=None, robot=request.robot, hazards=request.hazards,
                     closed_doors=request.closed_doors)
    try:
        grid = site.grid(storey)
        labels = floor_passages(grid, site.robot, request.traffic)
        rooms = mission_rooms(site, storey, labels)
        rng = random.Random(request.seed)
        starts = [building.space(s) for s in request.starts] or rng.sample(rooms, min(request.robots, len(rooms)))
        if len(starts) < request.robots:
            raise BimnavError(f"{request.robots} robots need as many rooms to start in; the storey has "
                              f"{len(starts)} fit for missions")
        twins = {f"r{i + 1}": digital_twin(site, room, seed=request.seed * 100 + i, localization=request.localization)
                 for i, room in enumerate(starts)}
        return _run(site, twins, starts, _Missions(request, rooms, rng), grid, labels, request, on_progress)
    finally:
        site.close()


def _run(site, twins: dict[str, Twin], starts, missions: _Missions, grid, labels, request: FleetRequest,
         on_progress) -> FleetReport:
    bodies = RobotBodies([t.simulator for t in twins.values()])
    runtimes = {name: t.runtime for name, t in twins.items()}
    traffic = TrafficControl(labels, grid, runtimes, request.traffic)
    for name, runtime in runtimes.items():  # another robot's body: its returns, and what a detour keeps clear of
        runtime.obstacles.agents = lambda name=name, near=runtime.config.obstacle_memory_m: traffic.others(name, near)
        runtime.obstacles.agent_radius_m = site.robot.circumscribed_radius_m + AGENT_MARGIN_M
    report = FleetReport(robots=len(twins))
    here = {name: room.id for name, room in zip(twins, starts)}
    going: dict[str, tuple[str, float] | None] = dict.fromkeys(twins)
    names = list(twins)
    dt = next(iter(runtimes.values())).dt_s
    now = 0.0
    while True:
        for i, name in enumerate(names):
            runtime = runtimes[name]
            trip = going[name]
            if trip is not None and runtime.state not in TERMINAL and now - trip[1] > request.max_mission_s:
                runtime.fail(f"not there after {request.max_mission_s:.0f} s")
            if trip is not None and runtime.state in TERMINAL and name in traffic.making_way:
                runtime.move(traffic.making_way.pop(name))  # stepped aside: the mission goes on from there
            if trip is not None and runtime.state in TERMINAL:
                _ended(report, name, here[name], trip, runtime, site, now)
                if runtime.state == MissionState.SUCCEEDED:
                    here[name] = trip[0]
                going[name] = trip = None
                report.sim_time_s = now
                if on_progress is not None:
                    on_progress(report)
            if trip is None:
                taken = {g[0] for g in going.values() if g is not None} | {h for n, h in here.items() if n != name}
                goal = missions.next_goal(i, here[name], taken)
                if goal is not None:
                    going[name] = (goal, now)
                    runtime.move(goal)
                    if runtime.state == MissionState.FAILED:  # no way planned: it ends where it began
                        continue
        if all(g is None for g in going.values()):
            break
        traffic.step(now)
        for name in names:
            runtimes[name].tick()
        for name in names:
            twins[name].simulator.advance(dt)
        now += dt
    report.deadlocks = traffic.deadlocks
    report.robot_collisions = bodies.collisions
    report.collisions = sum(t.simulator.collisions for t in twins.values())
    report.sim_time_s = now
    return report


def _ended(report: FleetReport, name: str, start: str, trip: tuple[str, float], runtime, site: Site, now: float) -> None:
    building = site.building
    row = {"robot": name, "from": building.space(start).label, "to": building.space(trip[0]).label,
           "outcome": runtime.state.value, "sim_time_s": round(now - trip[1], 1)}
    report.missions += 1
    report.runs.append(row)
    if runtime.state == MissionState.SUCCEEDED:
        report.succeeded += 1
    else:
        report.failed += 1
        report.failures.append({"robot": name, "from": row["from"], "to": row["to"], "reason": runtime.reason})
