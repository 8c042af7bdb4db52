"""Paper Fig. 11, in the digital twin: the A* path and the semantic route, without and with a
construction zone.

For each building: a mission in each mode from a start room to a goal across the floor (the demo's
two corridors; on Office_A the README tutorial's 121 → GEOINT); then the largest room the A* path
crossed (neither start nor goal) that some route can avoid is flagged as a construction zone, and both
modes drive again. The semantic planner goes round it; A*, which knows only geometry, does not.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bimnav.app.exports.preview import write_preview
from bimnav.app.sanitize import markdown_text as md
from bimnav.app.sanitize import plot_text
from bimnav.app.services.simulate import SimulationRequest, simulate
from bimnav.app.services.twin import TrialReport
from bimnav.building import Building
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import (
    OFFICE_A,
    OFFICE_A_TRIP,
    demo_model,
    find_model,
    headline,
    show,
    spread,
    write_section,
)
from bimnav.grid import OccupancyGrid
from bimnav.navigation import Mode, Site

_PAPER = paper.section("hazard")
PAPER = _PAPER["text"]


@dataclass(frozen=True)
class Driven:
    """What the figure keeps of a mission's twin: its grid and the path the robot drove."""

    grid: OccupancyGrid
    trail: np.ndarray


def _mission_job(job: tuple[str, str, str, str, int, tuple[str, ...]]) -> tuple[TrialReport, Driven]:
    """One mission (for :func:`~bimnav.experiments.parallel.pmap`): the model's file, the rooms, the
    mode, the seed, the rooms flagged."""
    source, start, goal, mode, seed, hazards = job
    report, twin = simulate(parallel.building(source), SimulationRequest(start, goal, mode=Mode(mode), seed=seed,
                                                                         hazards=hazards))
    return report, Driven(twin.grid, twin.score.trail())


def hazard_runs(building: Building, start: str, goal: str, *, seed: int = 0) -> dict:
    return hazards_runs([(building, start, goal)], seed=seed)[0]


def hazards_runs(cases: list[tuple[Building, str, str]], *, seed: int = 0, more_seeds: tuple[int, ...] = ()) -> list[dict]:
    """Per case (building, start, goal): a mission in each mode, then again with the largest room the A*
    path crossed that a route can avoid flagged (``runs``: name → (report, :class:`Driven`); ``hazard``);
    with ``more_seeds``, the missions with the zone on those seeds too (``crossings``: mode → the zone's
    crossings on ``seed`` and each of them, in order)."""
    modes = ("basic", "semantic")
    first = iter(parallel.pmap(_mission_job, [(str(b.source), start, goal, mode, seed, ()) for b, start, goal in cases
                                              for mode in modes], label="Fig. 11 missions"))
    results: list[dict[str, Any]] = []
    for building, start, goal in cases:
        runs = {mode: next(first) for mode in modes}
        basic_rooms = runs["basic"][0].rooms_visited
        ends = {building.space(start).label, building.space(goal).label}
        crossed = sorted((s for s in building.spaces if s.label in basic_rooms and s.label not in ends),
                         key=lambda s: -s.area_m2)
        results.append({"runs": runs, "hazard": next((s for s in crossed if _avoidable(building, start, goal, s.id)),
                                                     None)})
    seeds = (seed, *(s for s in more_seeds if s != seed))
    again = [(str(b.source), start, goal, mode, s, (r["hazard"].id,)) for (b, start, goal), r in zip(cases, results)
             if r["hazard"] is not None for s in seeds for mode in modes]
    second = iter(parallel.pmap(_mission_job, again, label="Fig. 11 missions with the zone"))
    for r in results:
        if r["hazard"] is not None:
            driven = [{mode: next(second) for mode in modes} for _ in seeds]
            r["runs"] |= {f"{mode}+hazard": driven[0][mode] for mode in modes}
            r["crossings"] = {mode: [d[mode][0].hazard_crossings for d in driven] for mode in modes}
            r["seeds"] = list(seeds)
    return results


def crossings_headline(key: str, hazard: str, crossings: dict[str, list[int]]) -> dict:
    """Fig. 11's row of the report's first table: how often each mode's mission crossed the zone, over seeds."""
    semantic, basic = crossings["semantic"], crossings["basic"]
    n = len(semantic)
    ours = (f"semantic crossed on {sum(c > 0 for c in semantic)}/{n} seeds, A* on {sum(c > 0 for c in basic)}/{n}; "
            f"crossings a mission: {show(spread(semantic), 1)} / {show(spread(basic), 1)}")
    if any(semantic):
        agrees = "no: the semantic route crossed the zone"
    elif all(basic):
        agrees = "yes"
    elif any(basic):
        agrees = "partly: A* crossed on some seeds only"
    else:
        agrees = "no: A* kept out too"
    return headline(f"Fig. 11 ({key}, zone {md(hazard)}): missions that crossed it, semantic / A*",
                    _PAPER["crossings"], ours, agrees)


def _avoidable(building: Building, start: str, goal: str, space_id: str) -> bool:
    """Whether some room route reaches the goal without entering ``space_id``."""
    site = Site(building)
    site.set_hazard(space_id)
    return not site.planner.route(start, goal).hazards_touched


def run_hazard_experiment(out_dir: Path, *, office_a: Path | None = None,
                          cases: list[tuple[str, Building, str, str]] | None = None, seeds: int = 10) -> dict:
    """Fig. 11 on the demo building and Office_A, or on ``cases`` (key, building, start room, goal room);
    the zone chosen on seed 0, the missions with it driven on seeds 0 … ``seeds`` − 1."""
    out_dir.mkdir(parents=True, exist_ok=True)
    skipped = None
    if cases is None:
        cases = [("demo", demo_model(out_dir), _PAPER["start"], _PAPER["goal"])]
        office_a = office_a or find_model(OFFICE_A)
        if office_a is not None and office_a.exists():
            cases.append(("office_a", parallel.building(str(office_a)), *OFFICE_A_TRIP))  # read once a run
        else:
            skipped = f"{OFFICE_A} not found (pass --office-a PATH)"
    summary: dict = {"buildings": {}}
    lines = ["## A* and the semantic planner with a construction zone (paper Fig. 11)", ""]
    if skipped:
        summary["skipped"] = skipped
        lines += [f"*Office_A skipped: {skipped}.*", ""]
    results = hazards_runs([c[1:] for c in cases], more_seeds=tuple(range(1, seeds)))
    for (key, building, start, goal), result in zip(cases, results):
        hazard = result["hazard"]
        rows = {}
        for name, (report, _) in result["runs"].items():
            rows[name] = report.to_dict() | {"rooms": report.rooms_visited}
        summary["buildings"][key] = {"building": building.name, "start": building.space(start).label,
                                     "goal": building.space(goal).label,
                                     "hazard": hazard.label if hazard else None, "runs": rows,
                                     "crossings_over_seeds": result.get("crossings"), "seeds": result.get("seeds")}
        lines += [f"### {md(building.name)}: {md(building.space(start).label)} → {md(building.space(goal).label)}", ""]
        if hazard is not None:
            lines += [f"Construction zone: **{md(hazard.label)}** (the largest room the A* path crossed that a route "
                      "can avoid).", ""]
        lines += ["| run | outcome | distance (m) | time (s) | hazard crossings | rooms |", "|---|---|---|---|---|---|"]
        for name, r in rows.items():
            lines.append(f"| {name} | {r['outcome']} | {r['distance_m']:.1f} | {r['sim_time_s']:.0f} | "
                         f"{r['hazard_crossings']} | {len(r['rooms'])} |")
        for suffix, hazards in (("", ()), ("+hazard", (hazard.id,) if hazard else ())):
            if f"basic{suffix}" not in result["runs"]:
                continue
            grid = result["runs"][f"semantic{suffix}"][1].grid
            routes = [(result["runs"][f"basic{suffix}"][1].trail, "red", "A* (basic mode)"),
                      (result["runs"][f"semantic{suffix}"][1].trail, "gold", "semantic planner")]
            picture = f"hazard_{key}{suffix.replace('+', '_')}.png"
            write_preview(out_dir / picture, building, grid, hazards=hazards, routes=routes,
                          title=f"{plot_text(building.name)}: driven paths{' with the construction zone' if hazards else ''}")
            lines += ["", f"![{key}{suffix}]({picture})"]
        lines.append("")
    headlines: list[dict] = []
    for key, b in summary["buildings"].items():
        runs = b["runs"]
        if b["hazard"] is None or "semantic+hazard" not in runs:
            continue
        headlines.append(crossings_headline(key, b["hazard"], b["crossings_over_seeds"]))
    summary["headline"] = headlines
    driven_on = f"seeds 0–{seeds - 1}" if seeds > 1 else "seed 0 only"
    lines += [f"The tables and pictures are of seed 0; the zone, chosen there, is driven with on {driven_on} "
              "(each mode a mission a seed) for the crossings in the report's first table."]
    return write_section(out_dir, "hazard", "\n".join(lines), summary, paper=PAPER)
