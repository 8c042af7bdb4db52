"""The site as built, found on whole missions: the twin plans on the demo building's design and drives in
its as-built variant (``bimnav demo-building --as-built``) on a survey that visits every room in turn,
steering on its own estimate (the BIM-aware bridge); the deviations it reports are scored against the
two files' differences — the wall the design has and the as-built file lacks (by GlobalId), the wall the
as-built file has and the design lacks (by geometry), the door the layout says pallets block. The same
survey in the as-designed world must report none.
"""

from __future__ import annotations

import time
from pathlib import Path

from shapely import wkt
from shapely.geometry.base import BaseGeometry

from bimnav.app.services.twin import digital_twin
from bimnav.building import Building
from bimnav.building import demo as layout
from bimnav.experiments import paper
from bimnav.experiments.report import write_section
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation import Site
from bimnav.navigation.deviation_finder import DeviationConfig
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED, EXTRA_PARTITION, WALL_NOT_BUILT, Deviation
from bimnav.navigation.element_finder import ElementFinderConfig

_PAPER = paper.section("as_built")
TOUR = tuple(_PAPER["tour"])  # the demo building's rooms in turn, from START and back
START = _PAPER["start"]
LEG_LIMIT_S = 300.0
PAPER = _PAPER["text"]


def known_differences(design: Building, as_built: Building) -> list[tuple[str, object]]:
    """The as-built file's differences from the design, as (kind, GlobalId or footprint)."""
    built, planned = {w.id for w in as_built.walls}, {w.id for w in design.walls}
    known: list[tuple[str, object]] = [(WALL_NOT_BUILT, w.id) for w in design.walls if w.id not in built]
    known += [(EXTRA_PARTITION, w.footprint) for w in as_built.walls if w.id not in planned]
    known += [(DOOR_BLOCKED, design.door(layout.AS_BUILT_BLOCKED_DOOR).id)]
    return known


def matches(deviation: Deviation, known: tuple[str, object]) -> bool:
    """A partition matches a wall the design lacks when each lies within 0.3 m of the other's middle and
    outline; a wall or door deviation matches by the GlobalId of its element."""
    kind, what = known
    if kind == EXTRA_PARTITION:
        assert isinstance(what, BaseGeometry)
        seen = wkt.loads(deviation.footprint_wkt)
        return deviation.kind == EXTRA_PARTITION and seen.buffer(0.3).contains(what.centroid) and \
            what.buffer(0.3).contains(seen)
    if kind == DOOR_BLOCKED:
        return deviation.kind in (DOOR_BLOCKED, DOOR_CLOSED) and deviation.element == what
    return deviation.kind == kind and deviation.element == what


def precision_recall(found: list[Deviation], known) -> tuple[float, float]:
    """Of the deviations found, the share that match a known difference; of those, the share found."""
    true_found = sum(any(matches(d, k) for k in known) for d in found)
    recalled = sum(any(matches(d, k) for d in found) for k in known)
    return (true_found / len(found) if found else 1.0), (recalled / len(known) if known else 1.0)


def survey_tour(design: Building, world: Building, *, seed: int) -> tuple[Site, dict]:
    """Drive the tour of every room in ``world``, planning on ``design``; the site and how the tour went."""
    site = Site(design)
    twin = digital_twin(site, design.space(START), seed=seed, world=world, elements=ElementFinderConfig(),
                        deviations=DeviationConfig())
    started, outcomes = time.perf_counter(), []
    for room in TOUR:
        twin.runtime.move(room)
        outcomes.append(twin.run(max_time_s=LEG_LIMIT_S).outcome.value)
    twin.runtime.settle_findings()
    return site, {"legs_succeeded": outcomes.count("SUCCEEDED"), "legs": len(outcomes),
                  "sim_time_s": round(twin.simulator.time_s, 1), "wall_time_s": round(time.perf_counter() - started, 1),
                  "collisions": twin.simulator.collisions,
                  "rooms_scanned": len(site.conditions.last_scanned_s)}


def run_as_built_experiment(out_dir: Path, *, seeds: int = 5) -> dict:
    design = load_building(write_demo_building(out_dir / "design.ifc"))
    as_built = load_building(write_demo_building(out_dir / "asbuilt.ifc", as_built=True))
    known = known_differences(design, as_built)
    rows: list[str] = []
    summary: dict = {"seeds": {}}
    for seed in range(seeds):
        site, tour = survey_tour(design, as_built, seed=seed)
        found = site.deviations()
        precision, recall = precision_recall(found, known)
        plain, plain_tour = survey_tour(design, design, seed=seed)
        false_alarms = len(plain.deviations())
        summary["seeds"][seed] = {"precision": precision, "recall": recall, "found": [d.to_dict() for d in found],
                                  "as_designed_deviations": false_alarms, "tour": tour, "as_designed_tour": plain_tour}
        rows.append(f"| {seed} | {precision:.2f} | {recall:.2f} | "
                    f"{', '.join(f'{d.kind} ({d.confidence:.2f})' for d in found) or 'none'} | {false_alarms} | "
                    f"{tour['legs_succeeded']}/{tour['legs']}, {tour['rooms_scanned']} rooms scanned, "
                    f"{tour['sim_time_s']:.0f} s simulated, {tour['collisions']} collisions | "
                    f"{plain_tour['legs_succeeded']}/{plain_tour['legs']} |")
    markdown = ("# As-built deviations\n\n" + (__doc__ or "") + "\n"
                "| seed | precision | recall | found (confidence) | deviations as designed | tour as built | "
                "tour as designed |\n| --- | --- | --- | --- | --- | --- | --- |\n" + "\n".join(rows) + "\n")
    return write_section(out_dir, "as-built", markdown, summary, paper=PAPER)
