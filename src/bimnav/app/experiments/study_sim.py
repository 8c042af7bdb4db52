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

from pathlib import Path

import numpy as np

from bimnav.app.experiments.report import demo_model, write_section
from bimnav.app.study import StudyLog, analyze, format_tables, read_log
from bimnav.app.twin import digital_twin
from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.errors import GridError, NoPathError, NoRouteError
from bimnav.navigation import Site, plan_basic

TASK = layout.STUDY_TASK
NOTICE_HAZARD_P = 0.7  # a basic-mode operator sees that the A* line crosses the red room
RETRY_P = 0.35  # … or tries another point before moving
PAPER = ("Tables 2–3 (the paper, 22 people): basic mode took 1.37× the clicks per minute of semantic mode "
         "(p = 3.9 × 10⁻⁶), 47 s longer on average (not significant), and explored 80.79 m² less "
         "(significant); basic-mode paths crossed the red room in 31.8 % of runs, semantic mode never did. "
         "Ours come from scripted operators, not people: they show what the interface's mechanics imply, "
         "not how people behave.")


def operator_run(building: Building, mode: str, participant: int, log: StudyLog, *, seed: int) -> dict:
    rng = np.random.default_rng(seed * 7919 + participant)
    think = rng.uniform(2.0, 6.0)  # this operator's seconds per decision
    site = Site(building)
    hazard = site.set_hazard(TASK.avoid).id
    twin = digital_twin(site, building.space(TASK.start), seed=seed)
    runtime = twin.runtime
    pid = f"sim-{participant:02d}"
    clock = 0.0

    def click(name: str) -> None:
        nonlocal clock
        clock += rng.gamma(4.0, think / 4.0)
        log.click(pid, mode, clock, name)

    for room in (*TASK.visit, TASK.start):
        space = building.space(room)
        if mode == "semantic":
            click("room_select")
            click("generate_path")
            click("move")
            runtime.move(space.id, mode="semantic")
            start_time = runtime.robot.time_s
            runtime.run(max_time_s=TASK.limit_s)
            clock += runtime.robot.time_s - start_time
            continue
        target = _point_in(space, rng)
        click("map_click")
        click("plan")
        if rng.random() < RETRY_P:
            target = _point_in(space, rng)
            click("map_click")
            click("plan")
        legs = [target]
        path = runtime.plan(target, mode="basic")
        if path is not None and _crosses(runtime, path.points, hazard) and rng.random() < NOTICE_HAZARD_P:
            legs = _detour(runtime, space, target, hazard, rng, click)
        click("move")
        for leg in legs:
            start_time = runtime.robot.time_s
            runtime.move(leg, mode="basic")
            runtime.run(max_time_s=TASK.limit_s)
            clock += runtime.robot.time_s - start_time
    report = twin.report()
    site.close()
    for name, value in (("completion_time_s", clock), ("explored_area_m2", report.explored_area_m2),
                        ("hazard_crossings", report.hazard_crossings), ("rooms_visited", len(set(report.rooms_visited)))):
        log.result(pid, mode, clock, name, float(value))
    return {"participant": pid, "mode": mode, "completion_time_s": clock, "hazard_crossings": report.hazard_crossings,
            "explored_area_m2": report.explored_area_m2}


def _detour(runtime, space, target, hazard: str, rng, click) -> list[tuple[float, float]]:
    """A noticing operator's fix: a point in the next room the way round passes (the semantic
    route's rooms, as the map shows them), planned again, until the line from the last point to
    the target keeps out of the red room — a person looks at the new line before moving."""
    here = runtime.room_at(*runtime.poses.pose().xy)
    if here is None:
        return [target]
    try:
        rooms = runtime.site.planner.route(here.id, space.id).rooms[1:-1]
    except NoRouteError:
        return [target]
    legs: list[tuple[float, float]] = []
    for room_id in rooms:
        legs.append(_point_in(runtime.building.space(room_id), rng))
        click("map_click")
        click("plan")
        try:
            rest = plan_basic(runtime.planning, legs[-1], target)
        except (NoPathError, GridError):
            continue
        if not _crosses(runtime, rest.points, hazard):
            break
    return [*legs, target]


def _point_in(space, rng) -> tuple[float, float]:
    """Where a person clicks in a room: near its interior point, a little off."""
    x, y = space.interior_point
    return float(x + rng.normal(0, 0.4)), float(y + rng.normal(0, 0.4))


def _crosses(runtime, points: np.ndarray, space_id: str) -> bool:
    return any((room := runtime.room_at(x, y)) is not None and room.id == space_id for x, y in points[::10])


def run_study_experiment(out_dir: Path, *, operators: int = 8) -> dict:
    building = demo_model(out_dir)
    log = StudyLog()
    runs = []
    for participant in range(operators):
        order = ("semantic", "basic") if participant % 2 else ("basic", "semantic")
        for mode in order:
            runs.append(operator_run(building, mode, participant, log, seed=participant))
    (out_dir / "study_simulated.csv").write_text(log.csv())
    analysis = analyze(read_log(out_dir / "study_simulated.csv"))  # as `bimnav study analyze` reads it
    crossed = {m: float(np.mean([r["hazard_crossings"] > 0 for r in runs if r["mode"] == m])) for m in ("basic", "semantic")}
    summary = {"operators": operators, "simulated": True, "analysis": analysis, "runs_crossing_hazard": crossed}
    text = ["## The user study with simulated operators (paper Tables 2–3)", "",
            "**These are scripted operator models, not people.** " + __doc__.split("\n\n")[1].replace("\n", " "), "",
            f"{operators} simulated operators, each in both modes (order alternating). The click log is "
            "`study_simulated.csv`; `bimnav study analyze study_simulated.csv` prints the same tables.", "",
            "```", format_tables(analysis), "```", "",
            f"Runs whose path crossed HALL CENTRAL: basic {crossed['basic']:.0%}, semantic {crossed['semantic']:.0%}.",
            "", "![clicks per minute, and each operator's two runs](study_tables.png)"]
    _plot(analysis, runs, out_dir / "study_tables.png")
    return write_section(out_dir, "study", "\n".join(text), summary, paper=PAPER)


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

