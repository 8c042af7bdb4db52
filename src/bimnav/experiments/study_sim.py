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

import dataclasses
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bimnav.experiments import parallel
from bimnav.experiments.report import demo_model, headline, plot_sweep, show, spread, write_section
from bimnav.app.sanitize import markdown_text as md
from bimnav.app.study import StudyLog, analyze, format_tables, read_log
from bimnav.app.twin import digital_twin
from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.errors import GridError, NoPathError, NoRouteError
from bimnav.navigation import PlanningGrid, Site, plan_basic

TASK = layout.STUDY_TASK
NOTICE_HAZARD_P = 0.7  # a basic-mode operator sees that the A* line crosses the red room
RETRY_P = 0.35  # … or tries another point before moving
PAPER = ("Tables 2–3 (the paper, 22 people): basic mode took 1.37× the clicks per minute of semantic mode "
         "(p = 3.9 × 10⁻⁶), 47 s longer on average (not significant), and explored 80.79 m² less "
         "(significant); basic-mode paths crossed the red room in 31.8 % of runs, semantic mode never did. "
         "Ours come from scripted operators, not people: they show what the interface's mechanics imply, "
         "not how people behave.")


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
    runtime = twin.runtime
    pid = f"sim-{participant:02d}"
    clock = think_s = drive_s = 0.0
    failed: list[str] = []

    def click(name: str) -> None:
        nonlocal clock, think_s
        decision = rng.gamma(model.think_shape, think / model.think_shape)
        clock += decision
        think_s += decision
        log.click(pid, mode, clock, name)

    def drive(goal, room: str) -> None:
        nonlocal clock, drive_s
        start_time = runtime.robot.time_s
        runtime.move(goal, mode=mode)
        outcome = runtime.run(max_time_s=TASK.limit_s)
        clock += runtime.robot.time_s - start_time
        drive_s += runtime.robot.time_s - start_time
        if outcome.outcome.value != "SUCCEEDED":
            failed.append(f"{room}: {outcome.outcome.value}, {outcome.reason}")

    legs_done: list[dict] = []
    for room in (*TASK.visit, TASK.start):
        space = building.space(room)
        before = (think_s, drive_s)
        crossed = noticed = False
        if mode == "semantic":
            if model.semantic_slip_p > 0 and rng.random() < model.semantic_slip_p:
                click("room_select")  # the wrong room, seen in the path, picked again
                click("generate_path")
            click("room_select")
            click("generate_path")
            click("move")
            drive(space.id, room)
            legs_done.append({"room": room, "crossed": False, "noticed": False, "think_s": think_s - before[0],
                              "drive_s": drive_s - before[1]})
            continue
        target = _point_in(space, rng)
        click("map_click")
        click("plan")
        if rng.random() < model.retry_p:
            target = _point_in(space, rng)
            click("map_click")
            click("plan")
        legs = [target]
        path = runtime.plan(target, mode="basic")
        crossed = path is not None and _crosses(runtime, path.points, hazard)
        if crossed and rng.random() < model.notice_hazard_p:
            noticed = True
            legs = _detour(runtime, space, target, hazard, rng, click, model.detour)
        click("move")
        for leg in legs:
            drive(leg, room)
        legs_done.append({"room": room, "crossed": crossed, "noticed": noticed, "think_s": think_s - before[0],
                          "drive_s": drive_s - before[1]})
    report = twin.report()
    site.close()
    results = [("explored_area_m2", report.explored_area_m2), ("hazard_crossings", report.hazard_crossings),
               ("rooms_visited", len(set(report.rooms_visited))), ("failed_legs", len(failed))]
    if not failed:  # a run with a failed leg did not finish the task: it has no completion time
        results.insert(0, ("completion_time_s", clock))
    for name, value in results:
        log.result(pid, mode, clock, name, float(value))
    return {"participant": pid, "mode": mode, "completion_time_s": clock, "hazard_crossings": report.hazard_crossings,
            "explored_area_m2": report.explored_area_m2, "think_s": think_s, "drive_s": drive_s,
            "think_mean_s": think, "distance_m": report.distance_m,
            "clicks": sum(1 for row in log.rows if row[0] == pid and row[1] == mode and row[3] == "click"),
            "finished": not failed, "failed_legs": failed, "legs": legs_done}


def _operator_job(job: tuple[str, str, int, OperatorModel]) -> tuple[dict, list[tuple]]:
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


def _bootstrap_diff(runs: list[dict], key: str) -> list[float]:
    """Per operator who finished both runs: semantic − basic of ``key``."""
    pairs = _pairs(runs)
    return [p["semantic"][key] - p["basic"][key] for p in pairs]


def _pairs(runs: list[dict]) -> list[dict]:
    by: dict[str, dict] = {}
    for r in runs:
        by.setdefault(r["participant"], {})[r["mode"]] = r
    return [p for p in by.values() if {"semantic", "basic"} <= set(p) and p["semantic"]["finished"]
            and p["basic"]["finished"]]


def sensitivity(runs: list[dict], model: OperatorModel) -> dict:
    """How Table 3's headline (semantic − basic completion time; the paper: −47 s) moves with each
    chosen parameter of the operator model, computed from the runs already made (no new driving):

    - think time ×k: every decision's seconds scale by k (the same draws: uniform and gamma scale
      exactly), the robot's driving does not change: semantic − basic = k·Δthink + Δdrive, exact;
    - ``RETRY_P`` = r: a retry adds two decisions to a leg and moves the clicked point by some 0.4 m;
      in expectation r·5 legs·2 decisions·the operator's mean seconds (the point's move left out);
    - semantic slip s: a slip adds two decisions to a leg, in expectation s·5·2·the operator's mean;
    - ``NOTICE_HAZARD_P`` = p: each leg whose A* line crosses is noticed with probability p; both
      ways end at the same point, so in expectation a run's time mixes the legs' times: the recorded
      time plus (p − its noticed share)·(mean detoured − mean direct leg time, over the legs of all
      operators that crossed), and a run crosses unless every crossing leg is noticed."""
    pairs = _pairs(runs)
    if not pairs:
        return {}
    legs = len(TASK.visit) + 1
    think = np.array([p["semantic"]["think_s"] - p["basic"]["think_s"] for p in pairs])
    drive = np.array([p["semantic"]["drive_s"] - p["basic"]["drive_s"] for p in pairs])
    mean_think = np.array([p["basic"]["think_mean_s"] for p in pairs])  # the same operator in both modes
    base = think + drive
    out: dict = {"operators": len(pairs), "paper_s": -47.0}
    scales = [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0]
    out["think_scale"] = {"x": scales, "label": "think time (× the model's)",
                          "y": [spread(k * think + drive) for k in scales]}
    out["think_scale"]["break_even"] = float(-drive.mean() / think.mean()) if think.mean() < 0 else None
    retries = [0.0, 0.2, 0.35, 0.5, 0.75, 1.0]
    out["retry_p"] = {"x": retries, "label": "RETRY_P", "y": [spread(base - (r - model.retry_p) * legs * 2 * mean_think)
                                                           for r in retries]}
    slips = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0]
    out["semantic_slip_p"] = {"x": slips, "label": "semantic slip probability",
                              "y": [spread(base + (q - model.semantic_slip_p) * legs * 2 * mean_think) for q in slips]}
    crossing = [leg for p in pairs for leg in p["basic"]["legs"] if leg["crossed"]]
    noticed = [leg["think_s"] + leg["drive_s"] for leg in crossing if leg["noticed"]]
    direct = [leg["think_s"] + leg["drive_s"] for leg in crossing if not leg["noticed"]]
    notices = [0.0, 0.25, 0.5, 0.7, 0.9, 1.0]
    if noticed and direct:
        extra = float(np.mean(noticed) - np.mean(direct))
        per_run = [(sum(leg["crossed"] for leg in p["basic"]["legs"]),
                    sum(leg["noticed"] for leg in p["basic"]["legs"])) for p in pairs]
        out["notice_hazard_p"] = {
            "x": notices, "label": "NOTICE_HAZARD_P", "detour_extra_s": extra,
            "y": [spread(base - np.array([(q * k - n) * extra for k, n in per_run])) for q in notices],
            "crossing_runs": [float(np.mean([1 - q ** k for k, _ in per_run])) for q in notices]}
    return out


def _other_detour_rule(building: Building, runs: list[dict], model: OperatorModel, operators: int) -> dict:
    """Table 3's headline with the other detour rule: every basic-mode run driven again by the same
    operator (the same seed) with it, beside the same semantic runs (a rule is not a number: it needs
    new driving, not a formula)."""
    other = "shortest" if model.detour == "route" else "route"
    alternative = dataclasses.replace(model, detour=other)
    jobs = [(str(building.source), "basic", participant, alternative) for participant in range(operators)]
    again = [run for run, _ in parallel.pmap(_operator_job, jobs, label="basic runs with the other detour rule")]
    semantic = [r for r in runs if r["mode"] == "semantic"]
    out: dict = {"label": "the detour rule", "rules": [model.detour, other]}
    for rule, basic in ((model.detour, [r for r in runs if r["mode"] == "basic"]), (other, again)):
        out[rule] = {"difference_s": spread(_bootstrap_diff(semantic + basic, "completion_time_s"), worst="max"),
                     "basic_distance_m": spread([r["distance_m"] for r in basic]),
                     "basic_crossing_runs": float(np.mean([r["hazard_crossings"] > 0 for r in basic]))}
    return out


def run_study_experiment(out_dir: Path, *, operators: int = 8, model: OperatorModel | None = None) -> dict:
    model = model or OperatorModel(notice_hazard_p=NOTICE_HAZARD_P, retry_p=RETRY_P)
    building = demo_model(out_dir)
    log = StudyLog()
    jobs = [(str(building.source), mode, participant, model) for participant in range(operators)
            for mode in (("semantic", "basic") if participant % 2 else ("basic", "semantic"))]
    runs = []
    for run, logged in parallel.pmap(_operator_job, jobs, label="operators' runs"):  # as one process logs them
        runs.append(run)
        log.rows.extend(logged)
    (out_dir / "study_simulated.csv").write_text(log.csv())
    analysis = analyze(read_log(out_dir / "study_simulated.csv"))  # as `bimnav study analyze` reads it
    crossed = {m: float(np.mean([r["hazard_crossings"] > 0 for r in runs if r["mode"] == m])) for m in ("basic", "semantic")}
    unfinished = {m: [f"{r['participant']}: {'; '.join(r['failed_legs'])}" for r in runs if r["mode"] == m
                      and not r["finished"]] for m in ("basic", "semantic")}
    pairs = _pairs(runs)
    time_diff = spread(_bootstrap_diff(runs, "completion_time_s"), worst="max")
    area_diff = spread(_bootstrap_diff(runs, "explored_area_m2"), worst="min")
    ratio = spread([(p["basic"]["clicks"] / p["basic"]["completion_time_s"])
                    / (p["semantic"]["clicks"] / p["semantic"]["completion_time_s"]) for p in pairs], worst="min")
    crossing = spread([float(r["hazard_crossings"] > 0) for r in runs if r["mode"] == "basic"], worst="max")
    parts = {m: {k: spread([p[m][k] for p in pairs]) for k in ("think_s", "drive_s", "distance_m", "clicks")}
             for m in ("basic", "semantic")}
    for m in parts:
        parts[m]["speed_mps"] = spread([p[m]["distance_m"] / p[m]["drive_s"] for p in pairs], worst="min")
    legs = route_lengths(building)
    sweep = sensitivity(runs, model)
    if sweep:
        sweep["detour_rule"] = _other_detour_rule(building, runs, model, operators)
    summary = {"operators": operators, "simulated": True, "analysis": analysis, "runs_crossing_hazard": crossed,
               "unfinished_runs": {m: len(v) for m, v in unfinished.items()}, "unfinished": unfinished,
               "operator_model": {k: getattr(model, k) for k in model.__dataclass_fields__},
               "completion_difference_s": time_diff, "area_difference_m2": area_diff,
               "clicks_per_minute_ratio": ratio, "where_the_time_goes": parts, "route_lengths": legs,
               "sensitivity": sweep, "runs": [{k: v for k, v in r.items() if k != "legs"} for r in runs]}
    semantic_slower = time_diff["n"] and time_diff["low"] > 0
    extra_m = parts["semantic"]["distance_m"]["mean"] - parts["basic"]["distance_m"]["mean"] if pairs else 0.0
    think_gap = parts["basic"]["think_s"]["mean"] - parts["semantic"]["think_s"]["mean"] if pairs else 0.0
    speeds = {m: parts[m]["speed_mps"]["mean"] or 0.0 for m in parts}
    drive_gap = parts["semantic"]["drive_s"]["mean"] - parts["basic"]["drive_s"]["mean"] if pairs else 0.0
    summary["headline"] = [
        headline("Table 2: basic ÷ semantic clicks per minute", "1.37×", show(ratio, 2, "×"),
                 _agree(1.37, ratio, "partly: more clicks per minute in the basic mode, not the paper's ratio")),
        headline("Table 3: completion time, semantic − basic", "−47 s (basic slower; not significant)",
                 show(time_diff, 1, " s"),
                 "yes" if time_diff["n"] and time_diff["low"] <= -47.0 <= time_diff["high"] else
                 f"no: semantic slower — the semantic route drives {extra_m:.0f} m more ({drive_gap:.0f} s), "
                 f"its fewer clicks save {think_gap:.0f} s" if semantic_slower else "no"),
        headline("Table 3: explored area, semantic − basic", "+80.79 m² (significant)", show(area_diff, 1, " m²"),
                 "yes" if area_diff["n"] and area_diff["low"] > 0 and area_diff["low"] <= 80.79 <= area_diff["high"]
                 else ("partly: more, but the interval includes 0 (not significant)" if area_diff["n"]
                       and area_diff["mean"] > 0 and area_diff["low"] <= 0 else "no")),
        headline("basic-mode runs that crossed the red room", "31.8 %", show(crossing, 2),
                 "yes, within a wide interval; the chosen NOTICE_HAZARD_P sets it (see the sweep)"
                 if crossing["n"] and crossing["low"] <= 0.318 <= crossing["high"]
                 else "no: the chosen NOTICE_HAZARD_P sets it (see the sweep)"),
        headline("semantic-mode runs that crossed the red room", "0 %", f"{crossed['semantic']:.0%} (N = {operators})",
                 "yes" if crossed["semantic"] == 0 else "no"),
    ]
    rows = ["| mode | clicks | deciding (s) | driving (s) | distance (m) | mean speed (m/s) |", "|---|---|---|---|---|---|"]
    for m in ("basic", "semantic"):
        rows.append(f"| {m} | " + " | ".join(show(parts[m][k], d) for k, d in (("clicks", 1), ("think_s", 1),
                    ("drive_s", 1), ("distance_m", 1), ("speed_mps", 3))) + " |")
    leg_rows = ["| leg | semantic route (m) | A* (m) | A* crosses HALL CENTRAL | A* keeping out (m) |", "|---|---|---|---|---|"]
    leg_rows += [f"| {md(leg['leg'], max_chars=250)} | {leg['semantic_m']:.1f} | {leg['astar_m']:.1f} | "
                 f"{'yes' if leg['astar_crosses'] else 'no'} | {leg['astar_keepout_m']:.1f} |" for leg in legs]
    total = {k: sum(leg[k] for leg in legs) for k in ("semantic_m", "astar_m", "astar_keepout_m")}
    text = ["## The user study with simulated operators (paper Tables 2–3)", "",
            "**These are scripted operator models, not people.** " + __doc__.split("\n\n")[1].replace("\n", " "), "",
            _verdict(time_diff, area_diff), "",
            f"{operators} simulated operators, each in both modes (order alternating); intervals are bootstrap 95 % "
            "intervals of the mean over the operators who finished both runs, *worst* the worst operator. The click "
            "log is `study_simulated.csv`; `bimnav study analyze study_simulated.csv` prints the same tables.", "",
            "**The operator model's chosen parameters** (none measured on people):", "",
            *[f"- {line}" for line in model.disclosed()], "",
            f"Runs not finished (a leg failed or timed out; logged without a completion time, left out of Table 3): "
            f"basic {len(unfinished['basic'])}, semantic {len(unfinished['semantic'])}"
            + "".join(f"\n- {m}: {md(u, max_chars=600)}" for m in unfinished for u in unfinished[m]), "",
            *_fenced(format_tables(analysis)), "",
            f"Completion time, semantic − basic: {show(time_diff, 1, ' s')}; explored area, semantic − basic: "
            f"{show(area_diff, 1, ' m²')}.",
            f"Runs whose path crossed HALL CENTRAL: basic {crossed['basic']:.0%}, semantic {crossed['semantic']:.0%}.",
            "", "### Why the simulated semantic mode is slower", "",
            "Where each mode's time goes (per operator, mean [95 % interval], worst):", "", *rows, "",
            f"The robot's mean speed is {speeds['basic']:.2f} m/s in the basic mode and {speeds['semantic']:.2f} m/s in "
            f"the semantic mode, so speed does not explain it; the semantic runs are longer because the semantic route "
            f"is: {extra_m:+.0f} m a run on average, {drive_gap:+.0f} s of driving, against {think_gap:.0f} s fewer "
            "spent deciding. Each leg planned from room to room (HALL CENTRAL flagged):", "", *leg_rows, "",
            f"Over the task the semantic route is {total['semantic_m']:.0f} m, plain A* {total['astar_m']:.0f} m, and "
            f"the shortest A* path that keeps out of HALL CENTRAL {total['astar_keepout_m']:.0f} m: of the semantic "
            f"route's {total['semantic_m'] - total['astar_m']:.0f} m over A*, "
            f"{total['astar_keepout_m'] - total['astar_m']:.0f} m are the price of keeping out and "
            f"{total['semantic_m'] - total['astar_keepout_m']:.0f} m the room route's own (it goes room centre to door "
            "to room centre, not the shortest way). A basic-mode operator who does not notice the red room drives "
            "straight through it, and one who does follows the semantic route's rooms (the model's choice), so the "
            "basic runs are shorter by the legs they cross on. The paper's people took longer in the basic mode; "
            "the costs our model leaves out (reading the map, aiming the pointer at a point, second thoughts) "
            "would fall more on the basic mode, which takes more clicks a leg: the think-time sweep below shows "
            "how large they would have to be.", "",
            "![clicks per minute, and each operator's two runs](study_tables.png)"]
    if sweep:
        text += ["", "### Sensitivity of Table 3 to the operator model", "", _sweep_text(sweep), "",
                 "![how semantic − basic completion time moves with each chosen parameter](study_sensitivity.png)"]
        _plot_sweep(sweep, out_dir / "study_sensitivity.png")
    _plot(analysis, runs, out_dir / "study_tables.png")
    return write_section(out_dir, "study", "\n".join(text), summary, paper=PAPER)


def _fenced(text: str) -> list[str]:
    """``text`` as a Markdown code block whose fence no backtick run inside it can close."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return [fence, text, fence]


def _agree(paper: float, ours: dict, otherwise: str) -> str:
    """"yes" where the paper's value lies in our interval, else ``otherwise``."""
    if not ours["n"]:
        return "no runs"
    return "yes" if ours["low"] <= paper <= ours["high"] else otherwise


def _verdict(time_diff: dict, area_diff: dict) -> str:
    if not time_diff["n"]:
        return "**No operator finished both runs.**"
    said = []
    if time_diff["low"] > 0:
        said.append(f"the semantic mode is *slower* than the basic mode ({time_diff['mean']:+.1f} s, 95 % interval "
                    f"{time_diff['low']:+.1f} to {time_diff['high']:+.1f} s), the opposite of the paper (basic 47 s "
                    "slower)")
    elif not time_diff["low"] <= -47.0 <= time_diff["high"]:
        said.append(f"the completion-time difference ({time_diff['mean']:+.1f} s) is not the paper's −47 s")
    if area_diff["low"] <= 0:
        said.append(f"the area gain ({area_diff['mean']:+.1f} m²) is not significant (its interval includes 0; "
                    "the paper's +80.79 m² is)")
    if not said:
        return "**These results agree with the paper's Table 3.**"
    return "**Where this differs from the paper:** " + "; ".join(said) + "."


def _sweep_text(sweep: dict) -> str:
    lines = [f"Semantic − basic completion time (s; mean [95 % interval] over {sweep['operators']} operators) as each "
             "parameter moves, the others at the model's values; the paper's is −47 s (semantic faster). Computed "
             "from the runs above, no new driving (see `study_sim.sensitivity` for how each is exact or in "
             "expectation; at the model's own value an expectation need not equal the runs' own draws).", ""]
    for key in ("think_scale", "retry_p", "semantic_slip_p", "notice_hazard_p"):
        if key not in sweep:
            continue
        entry = sweep[key]
        holds = [x for x, y in zip(entry["x"], entry["y"]) if y["high"] < 0]
        cells = ", ".join(f"{x:g}: {y['mean']:+.0f} [{y['low']:+.0f}, {y['high']:+.0f}]"
                          for x, y in zip(entry["x"], entry["y"]))
        where = (f"semantic significantly faster (the paper's direction) from {min(holds):g}" if holds
                 else "semantic never significantly faster over this range")
        lines.append(f"- **{entry['label']}**: {cells} — {where}.")
    if "detour_rule" in sweep:
        d = sweep["detour_rule"]
        model_rule, other = d["rules"]
        said = []
        for rule in (model_rule, other):
            diff, mark = d[rule]["difference_s"], " (the model's)" if rule == model_rule else ""
            said.append(f"{_RULES[rule]}{mark}: {diff['mean']:+.0f} [{diff['low']:+.0f}, {diff['high']:+.0f}], basic "
                        f"runs {d[rule]['basic_distance_m']['mean']:.0f} m, {d[rule]['basic_crossing_runs']:.0%} "
                        "crossing the red room")
        neither = all(d[rule]["difference_s"]["high"] >= 0 for rule in d["rules"])
        lines.append(f"- **{d['label']}** (the basic runs driven again, the same operators and seeds): "
                     + "; ".join(said) + (" — semantic significantly faster with neither." if neither else "."))
    if sweep["think_scale"].get("break_even"):
        lines.append(f"- The two modes take the same time on average when every decision takes "
                     f"{sweep['think_scale']['break_even']:.1f}× the model's think time.")
    if "notice_hazard_p" in sweep:
        n = sweep["notice_hazard_p"]
        lines.append(f"- A noticed crossing leg costs {n['detour_extra_s']:+.0f} s more than a direct one; basic-mode "
                     "runs crossing the red room: " + ", ".join(f"p = {x:g}: {c:.0%}" for x, c in
                                                                  zip(n["x"], n["crossing_runs"])) + " (paper 31.8 %).")
    return "\n".join(lines)


_RULES = {"route": "points in the semantic route's rooms", "shortest": "points along the shortest way round"}


def _plot_sweep(sweep: dict, path: Path) -> None:
    panels = [{"label": sweep[key]["label"], "title": sweep[key]["label"], "x": sweep[key]["x"],
               "series": [{"label": "semantic − basic, mean", "y": [y["mean"] for y in sweep[key]["y"]],
                           "low": [y["low"] for y in sweep[key]["y"]], "high": [y["high"] for y in sweep[key]["y"]]}]}
              for key in ("think_scale", "retry_p", "semantic_slip_p", "notice_hazard_p") if key in sweep]
    plot_sweep(panels, path, ylabel="completion time, semantic − basic (s)",
               title=f"Table 3's headline against the operator model's chosen parameters ({sweep['operators']} operators)",
               hlines=[(0.0, "_nolegend_", {"color": "0.3", "lw": 0.8}),
                       (sweep["paper_s"], "the paper (−47 s)", {"color": "tab:green", "ls": "--"})])


def _plot(analysis: dict, runs: list[dict], path: Path) -> None:
    """Table 2 as bars (clicks per minute by type, mean ± sd), and Table 3 as each simulated
    operator's two completion times, a run that crossed the red room marked red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = ("basic", "semantic")
    table2 = analysis["table2_clicks_per_minute"]
    kinds = [k for k in table2["basic"] if any(table2[m][k]["mean"] > 0 for m in modes)]
    fig, (clicks, times) = plt.subplots(1, 2, figsize=(11, 4))
    x = np.arange(len(kinds))
    for i, mode in enumerate(modes):
        clicks.bar(x + (i - 0.5) * 0.4, [table2[mode][k]["mean"] for k in kinds], 0.4,
                   yerr=[table2[mode][k]["sd"] for k in kinds], capsize=3, label=f"{mode} mode")
    clicks.set_xticks(x, [k.replace("_", " ") for k in kinds], rotation=20)
    clicks.set_ylabel("clicks per minute")
    clicks.set_title("Table 2: clicks per minute (simulated operators)")
    clicks.legend()
    for participant in sorted({r["participant"] for r in runs}):
        pair = {r["mode"]: r for r in runs if r["participant"] == participant}
        if set(pair) != set(modes):
            continue
        minutes = [pair[m]["completion_time_s"] / 60 for m in modes]
        times.plot([0, 1], minutes, color="0.6", zorder=1)
        for j, mode in enumerate(modes):
            crossed = pair[mode]["hazard_crossings"] > 0
            times.scatter(j, minutes[j], color="tab:red" if crossed else "tab:blue", zorder=2)
    times.scatter([], [], color="tab:red", label="crossed the red room")
    times.scatter([], [], color="tab:blue", label="kept out")
    times.set_xticks([0, 1], [f"{m} mode" for m in modes])
    times.set_xlim(-0.4, 1.4)
    times.set_ylabel("completion time (min)")
    times.set_title("Table 3: each operator's two runs")
    times.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

