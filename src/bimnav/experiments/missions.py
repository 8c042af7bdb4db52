"""Missions between random rooms of real floors: do they succeed where a way exists?

For each building, pairs of rooms (4 m² or more) on one storey are drawn at random (a fixed seed)
among those the occupancy grid joins, so that a way exists; each pair is driven in the twin, in the
semantic mode, steered by the BIM-aware bridge (not by the simulator's truth), under seeds 0 and 1.
A failure is listed with the runtime's own reason.
"""

from __future__ import annotations

import random
import statistics
from pathlib import Path
from typing import Any

from bimnav.app.sanitize import markdown_text as md
from bimnav.app.services.simulate import SimulationRequest, simulate
from bimnav.building import Building
from bimnav.errors import NoRouteError
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import demo_model, find_model, headline, show, spread, write_section
from bimnav.navigation import Mode, Site
from bimnav.navigation.connectivity import floor_components

_PAPER = paper.section("missions")
# 04.ifc has no IfcSpace where it is walled: its rooms are derived from the walls and doors
MODELS = tuple(_PAPER["models"])
MIN_AREA_M2 = 4.0
PAPER = _PAPER["text"]


def random_pairs(building: Building, count: int, *, seed: int = 0) -> list[tuple[str, str]]:
    """Up to ``count`` distinct pairs ``(start, goal)`` of space ids, each on one storey, both of at
    least ``MIN_AREA_M2``, whose floors the occupancy grid joins; drawn storey first, then rooms."""
    site = Site(building)
    candidates: dict[str, list[tuple[str, str]]] = {}
    for storey in building.storeys:
        spaces = [s for s in building.spaces_on(storey.id) if s.area_m2 >= MIN_AREA_M2]
        floors = floor_components(site, storey.id, spaces) if len(spaces) > 1 else {}
        joined = [(a.id, b.id) for a in spaces for b in spaces
                  if a.id != b.id and a.id in floors and floors.get(b.id) == floors[a.id]]
        if joined:
            candidates[storey.id] = joined
    site.close()
    rng = random.Random(seed)
    pool = {k: list(v) for k, v in candidates.items()}
    pairs: list[tuple[str, str]] = []
    while len(pairs) < count and any(pool.values()):
        drawn = rng.choice(sorted(k for k, v in pool.items() if v))
        pairs.append(pool[drawn].pop(rng.randrange(len(pool[drawn]))))
    return pairs


def run_pairs(building: Building, pairs: list[tuple[str, str]], seeds: tuple[int, ...], name: str) -> dict:
    """Each pair driven under each seed, and how they went."""
    jobs = [(str(building.source), start, goal, seed) for start, goal in pairs for seed in seeds]
    return _scored(building, pairs, parallel.pmap(_mission_job, jobs, label=f"missions in {name}"))


def _scored(building: Building, pairs: list[tuple[str, str]], runs: list[dict[str, Any]]) -> dict:
    succeeded = [r for r in runs if r["outcome"] == "SUCCEEDED"]
    pair_ok = sum(all(r["outcome"] == "SUCCEEDED" for r in runs if (r["start"], r["goal"]) == (
        building.space(a).label, building.space(b).label)) for a, b in pairs)
    return {"building": building.name, "pairs": len(pairs), "runs": len(runs), "succeeded": len(succeeded),
            "success_rate": round(len(succeeded) / len(runs), 3) if runs else None,
            "pairs_all_seeds_succeeded": pair_ok, "collisions": sum(r["collisions"] for r in runs),
            "median_sim_time_s": round(statistics.median(r["sim_time_s"] for r in succeeded), 1) if succeeded else None,
            "median_distance_m": round(statistics.median(r["distance_m"] for r in succeeded), 1) if succeeded else None,
            "failures": [r for r in runs if r["outcome"] != "SUCCEEDED"], "runs_detail": runs}


def _mission_job(job: tuple[str, str, str, int]) -> dict[str, Any]:
    """One mission (for :func:`~bimnav.experiments.parallel.pmap`): the model's file, the two rooms'
    ids, the seed; the row the report keeps."""
    source, start, goal, seed = job
    building = parallel.building(source)
    row = {"start": building.space(start).label, "goal": building.space(goal).label, "seed": seed}
    try:
        report, _ = simulate(building, SimulationRequest(start, goal, mode=Mode.SEMANTIC, seed=seed))
    except NoRouteError as exc:  # a failed mission of the floor, that never left its start
        return row | {"outcome": "FAILED", "reason": str(exc), "collisions": 0, "sim_time_s": 0.0, "distance_m": 0.0}
    return row | {"outcome": report.outcome.value, "reason": report.reason, "collisions": report.collisions,
                  "sim_time_s": round(report.sim_time_s, 1), "distance_m": round(report.distance_m, 1)}


def _pairs_job(job: tuple[str, int]) -> list[tuple[str, str]]:
    source, count = job
    return random_pairs(parallel.building(source), count)


def run_missions_experiment(out_dir: Path, *, pairs: int = 20, seeds: tuple[int, ...] = (0, 1),
                            models: tuple[str, ...] = MODELS,
                            cases: list[tuple[str, str, Building]] | None = None) -> dict:
    """The demo building and ``models`` (found among the shared ones), or ``cases`` (key, label, building)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    skipped = []
    if cases is None:
        demo = demo_model(out_dir)
        cases = [("demo", demo.name, demo)]
        for name in models:
            path = find_model(name)
            if path is None:
                skipped.append(name)
            else:
                cases.append((path.stem, path.name, parallel.building(str(path))))  # read once a run
    summary: dict = {"pairs_per_building": pairs, "seeds": list(seeds), "buildings": {}, "skipped": skipped}
    lines = ["## Missions between random rooms of real floors", "",
             f"{pairs} random pairs of rooms (≥ {MIN_AREA_M2:g} m², one storey, joined on the grid) per building, "
             f"each driven in the semantic mode, steered by the BIM-aware bridge, under seeds "
             f"{', '.join(map(str, seeds))}.", "",
             "| building | pairs | missions | succeeded | pairs succeeded under every seed | collisions | "
             "median time (s) | median distance (m) |", "|---|---|---|---|---|---|---|---|"]
    drawn = parallel.pmap(_pairs_job, [(str(building.source), pairs) for _, _, building in cases])
    # every building's missions in one go, so that no core waits for the last mission of a building
    jobs = [(str(building.source), start, goal, seed) for (_, _, building), chosen in zip(cases, drawn)
            for start, goal in chosen for seed in seeds]
    results = iter(parallel.pmap(_mission_job, jobs, label="missions"))
    for (key, label, building), chosen in zip(cases, drawn):
        entry = _scored(building, chosen, [next(results) for _ in range(len(chosen) * len(seeds))]) | {"model": label}
        summary["buildings"][key] = entry
        rate = f"{entry['succeeded']}/{entry['runs']} ({entry['success_rate']:.0%})" if entry["runs"] else "-"
        lines.append(f"| {md(label)} | {entry['pairs']} | {entry['runs']} | {rate} | "
                     f"{entry['pairs_all_seeds_succeeded']}/{entry['pairs']} | {entry['collisions']} | "
                     f"{entry['median_sim_time_s']} | {entry['median_distance_m']} |")
    failures = [(key, f) for key, e in summary["buildings"].items() for f in e["failures"]]
    lines += ["", "Failures, with the runtime's reason:" if failures else "No mission failed.", ""]
    lines += [f"- {md(summary['buildings'][key]['model'])}: {md(f['start'])} → {md(f['goal'])} (seed {f['seed']}): "
              f"{f['outcome']}, {md(f['reason'], max_chars=400)}" for key, f in failures]
    if skipped:
        lines += ["", f"*Skipped (not found; set BIMNAV_SHARED): {', '.join(map(md, skipped))}.*"]
    outcomes = [float(r["outcome"] == "SUCCEEDED") for e in summary["buildings"].values() for r in e["runs_detail"]]
    share = spread(outcomes, worst="min")
    summary["success_rate"] = share
    summary["headline"] = [headline("missions between random rooms of real floors: share that succeeded",
                                    _PAPER["success_rate"], show(share, 3),
                                    "not comparable: the paper drives chosen rooms of one site")]
    lines += ["", f"Share of missions that succeeded, over every building: {show(share, 3)} (the interval is the "
              "bootstrap's over the missions, which are not independent: two seeds per pair)."]
    return write_section(out_dir, "missions", "\n".join(lines), summary, paper=PAPER)
