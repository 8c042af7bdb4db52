"""Paper Tables 2–3 with simulated operators — scripted models, **not people**.

Each simulated operator does the study task (visit four rooms, keep out of HALL CENTRAL, come
back) twice in the digital twin, once per mode, and every click is logged as the GUI logs a
person's. A *semantic-mode operator* picks each room from the list, generates the path, moves.
A *basic-mode operator* clicks a point in the room, plans, sometimes tries another point first,
and — when they notice that the A* path crosses the construction zone (not always) — adds
intermediate points in the rooms the way round passes, one by one, until the new line keeps out.
Thinking time per click is drawn per operator. The log goes through the same analysis as a real
study (`bimnav study analyze`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from bimnav.app.services.study import StudyLog
from bimnav.app.services.twin import digital_twin
from bimnav.building import Building, Space
from bimnav.building import demo as layout
from bimnav.errors import GridError, NoPathError, NoRouteError
from bimnav.experiments import parallel
from bimnav.navigation import MissionRuntime, PlanningGrid, Site, plan_basic

TASK = layout.STUDY_TASK
NOTICE_HAZARD_P = 0.7  # a basic-mode operator sees that the A* line crosses the red room
RETRY_P = 0.35  # … or tries another point before moving


@dataclass(frozen=True)
class OperatorModel:
    """Every chosen number of the simulated operators — chosen, none measured on people (the
    report lists them, and the sensitivity sweep moves each)."""

    notice_hazard_p: float = NOTICE_HAZARD_P  # a basic-mode operator sees the A* line cross the red room
    retry_p: float = RETRY_P  # … or tries another point before moving
    think_s: tuple[float, float] = (2.0, 6.0)  # each operator's mean seconds per decision, uniform in this
    think_shape: float = 4.0  # each decision's seconds: gamma of this shape about the operator's mean
    semantic_slip_p: float = 0.0  # a semantic-mode operator picks a wrong room first (0: never errs)
    # a noticing basic-mode operator's detour: "route", points in the rooms the semantic route passes
    # (the map shows the rooms; the operator follows the way round the planner would take), or
    # "shortest", points along the shortest way round the zone (an operator who finds the best one)
    detour: str = "route"

    def disclosed(self) -> list[str]:
        low, high = self.think_s
        return [f"`NOTICE_HAZARD_P` = {self.notice_hazard_p:g}: a basic-mode operator notices that the A* line "
                "crosses the red room, and then adds points round it",
                f"`RETRY_P` = {self.retry_p:g}: a basic-mode operator clicks a second point in the room before moving",
                f"think time: each operator's mean seconds per decision uniform in [{low:g}, {high:g}] s; each "
                f"decision gamma-distributed about it (shape {self.think_shape:g})",
                f"semantic-mode operators never err (slip probability {self.semantic_slip_p:g}): room, path, move, "
                "three clicks a leg",
                ("a basic-mode detour follows the semantic route: one point in each room the room route passes, "
                 if self.detour == "route" else
                 "a basic-mode detour follows the shortest way round the zone: one point in each room it passes, ")
                + "until the A* line from the last point keeps out",
                "a click is a decision: no time for the pointer's travel, for reading the map, or for learning",
                f"each leg may take {TASK.limit_s:g} s of robot time; one that fails or times out leaves the run "
                "unfinished (counted, not timed)"]


def operator_run(building: Building, mode: str, participant: int, log: StudyLog, *, seed: int,
                 model: OperatorModel | None = None, localization: str = "bridge") -> dict:
    """One simulated operator's run in ``mode``: the clicks logged, and what the time went into
    (``think_s`` deciding, ``drive_s`` the robot driving); a run with a leg that failed or timed out is
    logged without a completion time (``finished`` False, ``failed_legs`` the reasons)."""
    model = model or OperatorModel(notice_hazard_p=NOTICE_HAZARD_P, retry_p=RETRY_P)
    rng = np.random.default_rng(seed * 7919 + participant)
    think = rng.uniform(*model.think_s)  # this operator's seconds per decision
    site = Site(building)
    hazard = site.set_hazard(TASK.avoid).id
    twin = digital_twin(site, building.space(TASK.start), seed=seed, localization=localization)
    operator = _Operator(model, rng, think, log, f"sim-{participant:02d}", mode, twin.runtime)
    legs = [operator.leg(building.space(room), room, hazard) for room in (*TASK.visit, TASK.start)]
    report = twin.report()
    site.close()
    return operator.finish(report, legs)


@dataclass
class _Operator:
    """A simulated operator at work on one run: the clock, what the time went into, the clicks logged."""

    model: OperatorModel
    rng: np.random.Generator
    think: float  # this operator's mean seconds per decision
    log: StudyLog
    pid: str
    mode: str
    runtime: MissionRuntime
    clock: float = 0.0
    think_s: float = 0.0
    drive_s: float = 0.0
    failed: list[str] = field(default_factory=list)

    def click(self, name: str) -> None:
        decision = self.rng.gamma(self.model.think_shape, self.think / self.model.think_shape)
        self.clock += decision
        self.think_s += decision
        self.log.click(self.pid, self.mode, self.clock, name)

    def drive(self, goal, room: str) -> None:
        start_time = self.runtime.robot.time_s
        self.runtime.move(goal, mode=self.mode)
        outcome = self.runtime.run(max_time_s=TASK.limit_s)
        self.clock += self.runtime.robot.time_s - start_time
        self.drive_s += self.runtime.robot.time_s - start_time
        if outcome.outcome.value != "SUCCEEDED":
            self.failed.append(f"{room}: {outcome.outcome.value}, {outcome.reason}")

    def leg(self, space: Space, room: str, hazard: str) -> dict:
        """One leg of the task, to ``room``, in the run's mode: what the operator clicked and the robot drove."""
        before = (self.think_s, self.drive_s)
        crossed = noticed = False
        if self.mode == "semantic":
            if self.model.semantic_slip_p > 0 and self.rng.random() < self.model.semantic_slip_p:
                self.click("room_select")  # the wrong room, seen in the path, picked again
                self.click("generate_path")
            self.click("room_select")
            self.click("generate_path")
            self.click("move")
            self.drive(space.id, room)
        else:
            crossed, noticed = self._basic_leg(space, room, hazard)
        return {"room": room, "crossed": crossed, "noticed": noticed, "think_s": self.think_s - before[0],
                "drive_s": self.drive_s - before[1]}

    def _basic_leg(self, space: Space, room: str, hazard: str) -> tuple[bool, bool]:
        """A point clicked in the room (perhaps a second one), planned; a detour added where the operator
        notices that the line crosses the red room; whether it crossed, whether they noticed."""
        target = _point_in(space, self.rng)
        self.click("map_click")
        self.click("plan")
        if self.rng.random() < self.model.retry_p:
            target = _point_in(space, self.rng)
            self.click("map_click")
            self.click("plan")
        legs = [target]
        path = self.runtime.plan(target, mode="basic")
        crossed = path is not None and _crosses(self.runtime, path.points, hazard)
        noticed = False
        if crossed and self.rng.random() < self.model.notice_hazard_p:
            noticed = True
            legs = _detour(self.runtime, space, target, hazard, self.rng, self.click, self.model.detour)
        self.click("move")
        for leg in legs:
            self.drive(leg, room)
        return crossed, noticed

    def finish(self, report, legs: list[dict]) -> dict:
        """The run's results logged as the GUI logs them, and the run as the experiment keeps it."""
        results = [("explored_area_m2", report.explored_area_m2), ("hazard_crossings", report.hazard_crossings),
                   ("rooms_visited", len(set(report.rooms_visited))), ("failed_legs", len(self.failed))]
        if not self.failed:  # a run with a failed leg did not finish the task: it has no completion time
            results.insert(0, ("completion_time_s", self.clock))
        for name, value in results:
            self.log.result(self.pid, self.mode, self.clock, name, float(value))
        pid, mode = self.pid, self.mode
        return {"participant": pid, "mode": mode, "completion_time_s": self.clock,
                "hazard_crossings": report.hazard_crossings, "explored_area_m2": report.explored_area_m2,
                "think_s": self.think_s, "drive_s": self.drive_s, "think_mean_s": self.think,
                "distance_m": report.distance_m,
                "clicks": sum(1 for row in self.log.rows if row[0] == pid and row[1] == mode and row[3] == "click"),
                "finished": not self.failed, "failed_legs": self.failed, "legs": legs}


def operator_job(job: tuple[str, str, int, OperatorModel]) -> tuple[dict, list[tuple]]:
    """One operator's run in one mode (for :func:`~bimnav.experiments.parallel.pmap`): the run and its
    rows of the log."""
    source, mode, participant, model = job
    log = StudyLog()
    return operator_run(parallel.building(source), mode, participant, log, seed=participant, model=model), log.rows


def _detour(runtime, space, target, hazard: str, rng, click, rule: str = "route") -> list[tuple[float, float]]:
    """A noticing operator's fix: a point in the next room the way round passes (``rule``: the semantic
    route's rooms, as the map shows them, or the shortest way round the zone), planned again, until the
    line from the last point to the target keeps out of the red room — a person looks at the new line
    before moving."""
    legs: list[tuple[float, float]] = []
    ways = _route_points(runtime, space, rng) if rule == "route" else _shortest_way_round(runtime, target)
    for point in ways:
        legs.append(point)
        click("map_click")
        click("plan")
        try:
            rest = plan_basic(runtime.planning, legs[-1], target)
        except (NoPathError, GridError):
            continue
        if not _crosses(runtime, rest.points, hazard):
            break
    return [*legs, target]


def _route_points(runtime, space, rng) -> Iterator[tuple[float, float]]:
    """Where the ``route`` rule clicks, lazily (a point drawn only when clicked): one in each room of the
    semantic route from the robot's room to ``space``, ends left out."""
    here = runtime.room_at(*runtime.poses.pose().xy)
    if here is None:
        return
    try:
        rooms = runtime.site.planner.route(here.id, space.id).rooms[1:-1]
    except NoRouteError:
        return
    for room_id in rooms:
        yield _point_in(runtime.building.space(room_id), rng)


def _shortest_way_round(runtime, target) -> list[tuple[float, float]]:
    """Where the ``shortest`` rule clicks: the shortest path from the robot to ``target`` that keeps out
    of the zone (A* with the zone blocked), a point in the middle of its stretch in each room it passes,
    the robot's and the target's rooms left out."""
    try:
        way = plan_basic(PlanningGrid.from_grid(runtime.grid, keepout=True), runtime.poses.pose().xy, target)
    except (NoPathError, GridError):
        return []
    stretches: list[tuple[str, list]] = []
    for x, y in way.points[::10]:
        room = runtime.room_at(x, y)
        if room is None:
            continue
        if not stretches or stretches[-1][0] != room.id:
            stretches.append((room.id, []))
        stretches[-1][1].append((float(x), float(y)))
    return [points[len(points) // 2] for _, points in stretches[1:-1]]


def _point_in(space, rng) -> tuple[float, float]:
    """Where a person clicks in a room: near its interior point, a little off."""
    x, y = space.interior_point
    return float(x + rng.normal(0, 0.4)), float(y + rng.normal(0, 0.4))


def _crosses(runtime, points: np.ndarray, space_id: str) -> bool:
    return any((room := runtime.room_at(x, y)) is not None and room.id == space_id for x, y in points[::10])


def route_lengths(building: Building) -> list[dict]:
    """Each leg of the task planned from one room's interior point to the next's, with HALL CENTRAL
    flagged: the semantic route's path, the plain A* path (which may cross it), and the shortest A*
    path that keeps out of it — how much of the semantic mode's extra driving the room route itself adds."""
    from bimnav.geometry import Pose2D
    from bimnav.navigation.route_planners import PlanRequest, SemanticCascade

    site = Site(building)
    hazard = site.set_hazard(TASK.avoid).id
    twin = digital_twin(site, building.space(TASK.start), localization="truth")
    runtime = twin.runtime
    plain, keepout = runtime.obstacles.planning(keepout=False), runtime.obstacles.planning(keepout=True)
    cascade = SemanticCascade(site, runtime.rooms)
    legs = []
    rooms = (TASK.start, *TASK.visit, TASK.start)
    for a, b in zip(rooms, rooms[1:]):
        here, there = building.space(a), building.space(b)
        semantic = cascade.plan(PlanRequest(Pose2D(*here.interior_point, 0.0), there.id, there.interior_point, (),
                                            0.0, keepout)).path
        basic = plan_basic(plain, here.interior_point, there.interior_point)
        around = plan_basic(keepout, here.interior_point, there.interior_point)
        legs.append({"leg": f"{here.label} → {there.label}", "semantic_m": semantic.length_m, "astar_m": basic.length_m,
                     "astar_crosses": _crosses(runtime, basic.points, hazard), "astar_keepout_m": around.length_m})
    site.close()
    return legs


def paired_difference(runs: list[dict], key: str) -> list[float]:
    """Per operator who finished both runs: semantic − basic of ``key``."""
    return [p["semantic"][key] - p["basic"][key] for p in paired_runs(runs)]


def paired_runs(runs: list[dict]) -> list[dict]:
    """Per operator who finished both runs, ``{"basic": run, "semantic": run}``."""
    by: dict[str, dict] = {}
    for r in runs:
        by.setdefault(r["participant"], {})[r["mode"]] = r
    return [p for p in by.values() if {"semantic", "basic"} <= set(p) and p["semantic"]["finished"]
            and p["basic"]["finished"]]
