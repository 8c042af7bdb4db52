"""Paper Fig. 12, in the digital twin: a round trip, A* against the semantic planner.

The robot goes to a goal room and comes back. A* retraces its way; the semantic planner knows which
rooms the lidar has just scanned (the site state's scan times) and comes back through others. The
score is the floor area the lidar saw over the whole round trip.
"""

from __future__ import annotations

from pathlib import Path

from bimnav.app.experiments.report import OFFICE_A, OFFICE_A_TRIP, demo_model, find_model, write_section
from bimnav.app.preview import write_preview
from bimnav.app.twin import digital_twin
from bimnav.building import Building
from bimnav.navigation import Site

PAPER = ("Fig. 12 (the paper): on the return trip A* (left) retraces the same corridor, while the "
         "semantic planner (right) comes back through rooms not visited on the way out, so the robot "
         "explores more of the site. The paper shows the two paths and gives no area figure; ours is the "
         "area the lidar saw.")


def round_trip(building: Building, start: str, goal: str, mode: str, *, seed: int = 0) -> dict:
    site = Site(building)
    twin = digital_twin(site, building.space(start), seed=seed)
    outcomes = []
    for target in (goal, start):
        twin.runtime.move(building.space(target).id, mode=mode)
        outcomes.append(twin.run(max_time_s=900).outcome.value)
    report = twin.report()
    site.close()
    return {"mode": mode, "outcomes": outcomes, "explored_area_m2": round(report.explored_area_m2, 1),
            "distance_m": round(report.distance_m, 1), "sim_time_s": round(report.sim_time_s, 1),
            "rooms_visited": report.rooms_visited, "trail": twin.score.trail(), "grid": twin.grid}


def run_coverage_experiment(out_dir: Path, *, office_a: Path | None = None) -> dict:
    from bimnav.ifc import load_building

    out_dir.mkdir(parents=True, exist_ok=True)
    cases = [("demo", demo_model(out_dir), "CORRIDOR OUEST", "CORRIDOR EST")]
    office_a = office_a or find_model(OFFICE_A)
    summary: dict = {"buildings": {}}
    lines = ["## Return-trip coverage, A* against the semantic planner (paper Fig. 12)", ""]
    if office_a is not None and office_a.exists():
        office = load_building(office_a)
        cases.append(("office_a", office, *OFFICE_A_TRIP))
    else:
        summary["skipped"] = f"{OFFICE_A} not found (pass --office-a PATH)"
        lines += [f"*Office_A skipped: {summary['skipped']}.*", ""]
    for key, building, start, goal in cases:
        runs = {mode: round_trip(building, start, goal, mode) for mode in ("basic", "semantic")}
        basic, semantic = runs["basic"], runs["semantic"]
        entry = {"building": building.name, "start": building.space(start).label, "goal": building.space(goal).label}
        for mode, r in runs.items():
            entry[mode] = {k: v for k, v in r.items() if k not in ("trail", "grid")}
        entry["area_gain_m2"] = round(semantic["explored_area_m2"] - basic["explored_area_m2"], 1)
        summary["buildings"][key] = entry
        lines += [f"### {building.name}: {entry['start']} → {entry['goal']} → {entry['start']}", "",
                  "| planner | outcomes | explored area (m²) | distance (m) | time (s) | rooms |",
                  "|---|---|---|---|---|---|"]
        for mode, label in (("basic", "A*"), ("semantic", "semantic")):
            r = runs[mode]
            lines.append(f"| {label} | {' / '.join(r['outcomes'])} | {r['explored_area_m2']:.1f} | "
                         f"{r['distance_m']:.1f} | {r['sim_time_s']:.0f} | {len(set(r['rooms_visited']))} |")
        lines += ["", f"The semantic round trip saw **{entry['area_gain_m2']:+.1f} m²** more floor than A*.", ""]
        picture = f"coverage_{key}.png"
        write_preview(out_dir / picture, building, semantic["grid"],
                      routes=[(basic["trail"], "red", "A* there and back"),
                              (semantic["trail"], "gold", "semantic there and back")],
                      title=f"{building.name}: round trips")
        lines += [f"![{key} round trips]({picture})", ""]
    return write_section(out_dir, "coverage", "\n".join(lines), summary, paper=PAPER)
