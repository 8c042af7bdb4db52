"""Paper Fig. 12, in the digital twin: a round trip, A* against the semantic planner.

The robot goes to a goal room and comes back. A* retraces its way; the semantic planner knows which
rooms the lidar has just scanned (the site state's scan times) and comes back through others. The
score is the floor area the lidar saw over the whole round trip — and, since a longer way round sees
more by driving more, that area per metre driven, over every room of the storey as the goal (a
distribution, not one pair): :func:`replayed_round_trip` plans each leg as the runtime does and casts
the lidar's scans along the planned path (no dynamics), which takes a second where driving takes a
minute; the driven trip of the figure is replayed too, to show how close the two are.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import numpy as np

from bimnav.app.exports.preview import write_preview
from bimnav.app.sanitize import markdown_text as md
from bimnav.app.sanitize import plot_text
from bimnav.app.services.twin import digital_twin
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
from bimnav.navigation import Site

_PAPER = paper.section("coverage")
PAPER = _PAPER["text"]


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


SCAN_STEP_M = 0.2  # a scan every 20 cm of path (the robot's lidar scans every 6 cm at 0.6 m/s)
MIN_AREA_M2 = 4.0


def replayed_round_trip(building: Building, start: str, goal: str, mode: str, *, grid=None) -> dict:
    """The round trip ``start`` → ``goal`` → ``start`` in ``mode`` planned, not driven: each leg as the
    runtime plans it from where the last ended, the lidar's scans (glass as a wall, no noise) cast every
    :data:`SCAN_STEP_M` along the path into the mission's own coverage bookkeeping, so rooms seen on the
    way out are marked scanned on the site when the return is planned, as in a driven mission. ``grid``:
    the storey's occupancy grid, built once for many trips (the replay changes nothing on it)."""
    from bimnav.geometry import Pose2D
    from bimnav.geometry.messages import LaserScan

    site = Site(building)
    if grid is not None:
        site.grid = lambda storey=None, **_: grid  # type: ignore[method-assign]
    twin = digital_twin(site, building.space(start), localization="truth")
    runtime, simulator = twin.runtime, twin.simulator
    world, robot = simulator.world, simulator.robot
    angles = np.linspace(-math.pi, math.pi, robot.lidar_beams, endpoint=False)
    low, high = robot.lidar_range_m
    draws = np.zeros((len(angles), 4))
    clock = 0.0
    legs: list[dict[str, Any]] = []
    for target in (goal, start):
        simulator.time_s = clock  # the planner weighs how recently each room was scanned
        path = runtime.plan(building.space(target).id, mode=mode)
        if path is None:
            site.close()
            return {"mode": mode, "ok": False, "reason": runtime.reason}
        points = path.points
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        along = np.concatenate([[0.0], np.cumsum(steps)])
        at = np.arange(0.0, along[-1] + 1e-9, SCAN_STEP_M)
        xs, ys = np.interp(at, along, points[:, 0]), np.interp(at, along, points[:, 1])
        yaws = np.arctan2(np.gradient(ys), np.gradient(xs)) if len(at) > 1 else np.zeros(1)
        rooms: list[str] = []
        for x, y, yaw in zip(xs, ys, yaws):
            lx, ly = world.local(float(x), float(y))
            ranges = world.cast(lx, ly, angles + yaw, high, draws, (1.0, 0.0, math.radians(90.0), 0.0, 0.0),
                                faces=simulator.sensors.lidar_faces)
            ranges[(ranges < low) | (ranges > high)] = np.inf
            pose = Pose2D(float(x), float(y), float(yaw))
            runtime.coverage.observe(pose, LaserScan(clock, angles, ranges, low, high), clock)
            clock += SCAN_STEP_M / 0.6
            room = runtime.room_at(float(x), float(y))
            if room is not None and (not rooms or rooms[-1] != room.label):
                rooms.append(room.label)
        legs.append({"distance_m": path.length_m, "area_after_m2": runtime.coverage.explored_m2, "rooms": rooms})
        simulator.state.x, simulator.state.y, simulator.state.yaw = float(xs[-1]), float(ys[-1]), float(yaws[-1])
    site.close()
    distance = sum(leg["distance_m"] for leg in legs)
    area = legs[-1]["area_after_m2"]
    return {"mode": mode, "ok": True, "distance_m": distance, "explored_area_m2": area, "area_per_m": area / distance
            if distance else 0.0, "return_new_area_m2": area - legs[0]["area_after_m2"],
            "return_new_rooms": sorted(set(legs[1]["rooms"]) - set(legs[0]["rooms"]))}


def storey_round_trips(building: Building, start: str, *, goals: int | None = None) -> list[dict]:
    """:func:`replayed_round_trip` in both modes from ``start`` to every other room of its storey of at
    least :data:`MIN_AREA_M2` (those neither mode reaches are counted, not scored); ``goals``: only the
    first so many (a test's)."""
    here = building.space(start)
    rooms = [s for s in building.spaces_on(here.storey or "") if s.id != here.id and s.area_m2 >= MIN_AREA_M2]
    modes = ("basic", "semantic")
    jobs = [(str(building.source), here.id, space.id, mode) for space in rooms[:goals] for mode in modes]
    done = iter(parallel.pmap(_replay_job, jobs, label=f"round trips replayed from {plot_text(here.label)}"))
    return [{"goal": space.label, **{mode: next(done) for mode in modes}} for space in rooms[:goals]]


@functools.cache
def _storey_grid(source: str, storey: str | None):
    """A storey's occupancy grid, built once per process (the replays change nothing on it)."""
    template = Site(parallel.building(source))
    grid = template.grid(storey)
    template.close()
    return grid


def _replay_job(job: tuple[str, str, str, str]) -> dict:
    source, start, goal, mode = job
    building = parallel.building(source)
    return replayed_round_trip(building, start, goal, mode, grid=_storey_grid(source, building.space(start).storey))


def _round_trip_job(job: tuple[str, str, str, str]) -> dict:
    source, start, goal, mode = job
    return round_trip(parallel.building(source), start, goal, mode)


def _storey_summary(pairs: list[dict]) -> dict:
    scored = [p for p in pairs if p["basic"]["ok"] and p["semantic"]["ok"]]
    gain = [p["semantic"]["explored_area_m2"] - p["basic"]["explored_area_m2"] for p in scored]
    per_m = [p["semantic"]["area_per_m"] - p["basic"]["area_per_m"] for p in scored]
    extra = [p["semantic"]["distance_m"] - p["basic"]["distance_m"] for p in scored]
    return {"pairs": len(pairs), "scored": len(scored), "area_gain_m2": spread(gain, worst="min"),
            "area_per_m_gain": spread(per_m, worst="min"), "extra_distance_m": spread(extra),
            "basic_area_per_m": spread([p["basic"]["area_per_m"] for p in scored], worst="min"),
            "semantic_area_per_m": spread([p["semantic"]["area_per_m"] for p in scored], worst="min"),
            "semantic_return_new_room": sum(bool(p["semantic"]["return_new_rooms"]) for p in scored),
            "semantic_more_per_m": sum(d > 0 for d in per_m)}


def _reading(storey: dict) -> str:
    g = storey["area_per_m_gain"]
    if not g["n"]:
        return ""
    if g["high"] < 0:
        return (" **Per metre driven the semantic round trip sees less floor than the A\\* one**: the extra floor "
                "it sees comes from driving further, not from a better way back.")
    if g["low"] > 0:
        return " Per metre driven the semantic round trip sees more floor than A*."
    return " Per metre driven the difference is not significant (its interval includes 0)."


def _plot_storey(pairs: list[dict], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scored = [p for p in pairs if p["basic"]["ok"] and p["semantic"]["ok"]]
    fig, (scatter, hist) = plt.subplots(1, 2, figsize=(10, 4))
    b = [p["basic"]["area_per_m"] for p in scored]
    s = [p["semantic"]["area_per_m"] for p in scored]
    new = [bool(p["semantic"]["return_new_rooms"]) for p in scored]
    scatter.scatter(b, s, c=["tab:orange" if n else "tab:blue" for n in new], s=18)
    top = max([*b, *s, 1.0]) * 1.05
    scatter.plot([0, top], [0, top], color="0.5", lw=0.8)
    scatter.scatter([], [], c="tab:orange", label="semantic return visits a new room")
    scatter.scatter([], [], c="tab:blue", label="it does not")
    scatter.set_xlabel("A*: floor seen per metre driven (m²/m)")
    scatter.set_ylabel("semantic: floor seen per metre driven (m²/m)")
    scatter.legend(fontsize=8)
    scatter.set_title("each goal room, one point")
    hist.hist([q - p for p, q in zip(b, s)], bins=20, color="tab:gray")
    hist.axvline(0.0, color="k", lw=0.8)
    hist.set_xlabel("semantic − A*, floor seen per metre (m²/m)")
    hist.set_ylabel("goal rooms")
    hist.set_title("the difference, over the storey")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_coverage_experiment(out_dir: Path, *, office_a: Path | None = None, goals: int | None = None) -> dict:
    """Fig. 12 driven on one pair per building, and replayed from its start to every room of the storey
    (``goals``: only the first so many rooms; 0: no replay at all, the driven figure alone)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    cases = [("demo", demo_model(out_dir), _PAPER["start"], _PAPER["goal"])]
    office_a = office_a or find_model(OFFICE_A)
    summary: dict = {"buildings": {}}
    lines = ["## Return-trip coverage, A* against the semantic planner (paper Fig. 12)", ""]
    if office_a is not None and office_a.exists():
        office = parallel.building(str(office_a))  # read once for every experiment of the run
        cases.append(("office_a", office, *OFFICE_A_TRIP))
    else:
        summary["skipped"] = f"{OFFICE_A} not found (pass --office-a PATH)"
        lines += [f"*Office_A skipped: {summary['skipped']}.*", ""]
    driven = iter(parallel.pmap(_round_trip_job, [(str(building.source), start, goal, mode)
                                                  for _, building, start, goal in cases for mode in ("basic", "semantic")],
                                label="round trips driven"))
    for key, building, start, goal in cases:
        runs = {mode: next(driven) for mode in ("basic", "semantic")}
        entry = _entry(building, start, goal, runs)
        summary["buildings"][key] = entry
        lines += _driven_section(out_dir, key, building, entry, runs)
        if goals == 0:
            continue
        lines += _replayed_section(out_dir, key, building, start, goal, entry, runs, goals=goals)
        if key == "office_a" or len(cases) == 1:
            summary["headline"] = _headline(key, building, start, entry, runs)
    return write_section(out_dir, "coverage", "\n".join(lines), summary, paper=PAPER)


def _entry(building: Building, start: str, goal: str, runs: dict[str, dict]) -> dict:
    """What summary.json keeps of a building's driven round trips (not their trails and grids)."""
    entry: dict = {"building": building.name, "start": building.space(start).label, "goal": building.space(goal).label}
    for mode, r in runs.items():
        entry[mode] = {k: v for k, v in r.items() if k not in ("trail", "grid")}
    entry["area_gain_m2"] = round(runs["semantic"]["explored_area_m2"] - runs["basic"]["explored_area_m2"], 1)
    return entry


def _names(entry: dict) -> dict[str, str]:
    return {k: md(entry[k]) for k in ("building", "start", "goal")}  # the model's text, shown as text


def _driven_section(out_dir: Path, key: str, building: Building, entry: dict, runs: dict[str, dict]) -> list[str]:
    """The driven round trips' table and picture."""
    names = _names(entry)
    lines = [f"### {names['building']}: {names['start']} → {names['goal']} → {names['start']}", "",
             "| planner | outcomes | explored area (m²) | distance (m) | time (s) | rooms |",
             "|---|---|---|---|---|---|"]
    for mode, label in (("basic", "A*"), ("semantic", "semantic")):
        r = runs[mode]
        lines.append(f"| {label} | {' / '.join(r['outcomes'])} | {r['explored_area_m2']:.1f} | "
                     f"{r['distance_m']:.1f} | {r['sim_time_s']:.0f} | {len(set(r['rooms_visited']))} |")
    lines += ["", f"The semantic round trip saw **{entry['area_gain_m2']:+.1f} m²** more floor than A*.", ""]
    picture = f"coverage_{key}.png"
    write_preview(out_dir / picture, building, runs["semantic"]["grid"],
                  routes=[(runs["basic"]["trail"], "red", "A* there and back"),
                          (runs["semantic"]["trail"], "gold", "semantic there and back")],
                  title=f"{plot_text(building.name)}: round trips")
    return lines + [f"![{key} round trips]({picture})", ""]


def _replayed_section(out_dir: Path, key: str, building: Building, start: str, goal: str, entry: dict,
                      runs: dict[str, dict], *, goals: int | None) -> list[str]:
    """The driven trip replayed, and the round trips from its start to every room of the storey
    (kept in ``entry``), with their picture."""
    basic, semantic = runs["basic"], runs["semantic"]
    replayed = {mode: replayed_round_trip(building, start, goal, mode) for mode in ("basic", "semantic")}
    entry["replayed"] = replayed
    lines = []
    if all(r["ok"] for r in replayed.values()):
        lines += ["Per metre driven the driven trip saw "
                  f"{basic['explored_area_m2'] / max(basic['distance_m'], 1e-9):.1f} m²/m (A*) and "
                  f"{semantic['explored_area_m2'] / max(semantic['distance_m'], 1e-9):.1f} m²/m (semantic). The "
                  "same trip planned and replayed (no dynamics): A* "
                  f"{replayed['basic']['distance_m']:.1f} m, {replayed['basic']['explored_area_m2']:.1f} m²; semantic "
                  f"{replayed['semantic']['distance_m']:.1f} m, {replayed['semantic']['explored_area_m2']:.1f} m².", ""]
    pairs = storey_round_trips(building, building.space(start).id, goals=goals)
    storey = _storey_summary(pairs)
    entry["storey"] = storey | {"pairs_detail": pairs}
    storey_name = building.storey(building.space(start).storey or "").name
    picture = f"coverage_{key}_storey.png"
    _plot_storey(pairs, out_dir / picture, f"{plot_text(building.name)}, {plot_text(storey_name)}: round trips from "
                                           f"{plot_text(entry['start'])} to each room ({storey['scored']} rooms)")
    return lines + [
        f"**Every room of {md(storey_name)} as the goal** (round trips from {_names(entry)['start']}, planned and "
        f"replayed, {storey['scored']} of {storey['pairs']} rooms of ≥ {MIN_AREA_M2:g} m² reached in both modes; mean "
        "[95 % interval], worst room):", "",
        "| | A* | semantic | semantic − A* |", "|---|---|---|---|",
        f"| floor seen per metre (m²/m) | {show(storey['basic_area_per_m'])} | "
        f"{show(storey['semantic_area_per_m'])} | {show(storey['area_per_m_gain'])} |",
        f"| floor seen (m²) | | | {show(storey['area_gain_m2'], 1)} |",
        f"| distance (m) | | | {show(storey['extra_distance_m'], 1)} |", "",
        f"The semantic return visits a room the way out did not on {storey['semantic_return_new_room']} of "
        f"{storey['scored']} trips; it sees more floor per metre driven than A* on "
        f"{storey['semantic_more_per_m']} of {storey['scored']}." + _reading(storey), "",
        f"![{key} storey]({picture})", ""]


def _headline(key: str, building: Building, start: str, entry: dict, runs: dict[str, dict]) -> list[dict]:
    """The report's first-table rows: Fig. 12 on the one pair, over every room of the storey, per metre."""
    names, storey = _names(entry), entry["storey"]
    label = md(building.storey(building.space(start).storey or "").name)
    g, area, extra = storey["area_per_m_gain"], storey["area_gain_m2"], storey["extra_distance_m"]
    more, scored, new_room = storey["semantic_more_per_m"], storey["scored"], storey["semantic_return_new_room"]
    return [
        headline(f"Fig. 12 ({key}, {names['start']} → {names['goal']} and back): floor seen, semantic − A*",
                 _PAPER["one_pair"], f"{entry['area_gain_m2']:+.1f} m² (one pair, one seed)",
                 f"yes, by driving {runs['semantic']['distance_m']:.0f} m against {runs['basic']['distance_m']:.0f} m"),
        headline(f"Fig. 12 over every room of {label} ({key}) as the goal: floor seen, semantic − A*",
                 _PAPER["every_room"], show(area, 1, " m²"),
                 ("yes" if area["n"] and area["low"] > 0 else "no") +
                 f": by driving {extra['mean']:+.1f} m more; a new room on the return on {new_room}/{scored}"),
        headline(f"Fig. 12 per metre driven, every room of {label} ({key}): semantic − A*", _PAPER["per_metre"],
                 show(g, 2, " m²/m"),
                 ("no: less floor per metre" if g["n"] and g["high"] < 0 else
                  "yes: more per metre" if g["n"] and g["low"] > 0 else "not significant either way")
                 + f" (semantic more on {more}/{scored})")]
