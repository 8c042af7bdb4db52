"""Progress on a real model: Office_A (IFC2X3, no schedule of its own) given a schedule beside a copy
(``office.schedule.csv``: for Level 1 and Level 2, the storey's envelope, then its partitions by zone, the
quarters of the extent of its walls' centres; the envelope those within 1 m of that extent), its site a copy
with the first half of Level 1's south-east partitions not yet built. A survey of Level 1 in the twin (bridge
localization) is scored as the demo's weeks are (:func:`bimnav.experiments.progress_series.score_week`),
on Friday 13 March 2026 at 17:00, when the plan has Level 1 built."""

from __future__ import annotations

import shutil
from datetime import datetime
from pathlib import Path

from bimnav.app.services.progress import progress
from bimnav.app.services.survey import SurveyRequest, run_survey
from bimnav.building import Building
from bimnav.building.progress_basis import BUILT, NOT_BUILT, percent_built
from bimnav.ifc import load_building
from bimnav.ifc.demo_schedule import write_without
from bimnav.navigation import SiteStore

ZONES = ("nord-ouest", "nord-est", "sud-ouest", "sud-est")
STOREYS = ("Level 1", "Level 2")
DATE = datetime(2026, 3, 13, 17)


def zones(building: Building, storey: str) -> tuple[list[str], dict[str, list[str]]]:
    """The storey's opaque walls: those within 1 m of the extent of their centres (the envelope), and the
    others by the quarter of that extent they stand in."""
    walls = [w for w in building.walls if w.storey == storey and not w.is_glass]
    centres = {w.id: w.footprint.centroid for w in walls}
    xs, ys = [c.x for c in centres.values()], [c.y for c in centres.values()]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    envelope = [i for i, c in centres.items() if min(abs(c.x - x0), abs(c.x - x1), abs(c.y - y0), abs(c.y - y1)) < 1.0]
    found: dict[str, list[str]] = {z: [] for z in ZONES}
    for i, c in centres.items():
        if i not in envelope:
            found[("nord" if c.y >= (y0 + y1) / 2 else "sud") + "-" + ("est" if c.x >= (x0 + x1) / 2 else "ouest")].append(i)
    return envelope, found


def write_office_case(office: Path, folder: Path) -> tuple[Path, Path, list[str]]:
    """``folder``/office.ifc (a copy of ``office``) with its schedule beside it, ``folder``/site.ifc; the
    design's path, the site's, and the walls the site lacks."""
    folder.mkdir(parents=True, exist_ok=True)
    design = folder / "office.ifc"
    shutil.copy(office, design)
    building = load_building(design)
    rows, late = ["id,task,parent,start,finish,elements"], []
    for n, storey in enumerate(s for s in building.storeys if s.name in STOREYS):
        envelope, by_zone = zones(building, storey.id)
        first, week = f"N{n + 1}", 7 * n
        rows += [f"{first},{storey.name},,,,", f"{first}.E,{storey.name} – enveloppe,{first},"
                 f"2026-03-{2 + week:02d},2026-03-{6 + week:02d}," + " ".join(envelope)]
        rows += [f"{first}.{k},{storey.name} – cloisons {zone},{first},2026-03-{9 + week:02d},2026-03-{13 + week:02d},"
                 + " ".join(by_zone[zone]) for k, zone in enumerate(ZONES, start=1)]
        if n == 0:
            late = by_zone["sud-est"][:len(by_zone["sud-est"]) // 2]
    (folder / "office.schedule.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    return design, write_without(design, folder / "site.ifc", late), late


def survey_office(design: Path, site: Path, *, seed: int) -> dict:
    """Survey Level 1 of ``design`` driving in ``site``; each judged element's verdict against the site's
    file (``{"said->true": count}`` over those seen), how many were not observed, and the tasks behind."""
    building, world = load_building(design), load_building(site)
    schedule = building.schedule
    assert schedule is not None  # the CSV beside the copy
    state = site.with_name(f"site-{seed}.db")
    state.unlink(missing_ok=True)
    result = run_survey(building, SurveyRequest(storey=STOREYS[0], seed=seed, world=world, state=state))
    store = SiteStore(state)
    try:
        runs = store.survey_runs()
    finally:
        store.close()
    report = progress(building, runs[-1], DATE, runs)
    standing = {w.id for w in world.walls} | {c.id for c in world.columns}
    counts: dict[str, int] = {}
    truth: dict[str, str] = {}
    for element in report["elements"]:
        truth[element["id"]] = true = BUILT if element["id"] in standing else NOT_BUILT
        key = f"{element['state']}->{true}"
        counts[key] = counts.get(key, 0) + 1
    return {"seed": seed, "outcome": result.outcome, "collisions": result.collisions, "counts": counts,
            "behind": sorted(t["name"] for t in report["tasks"] if t["behind"]),
            "tasks": [_task(schedule.elements_of(t["id"]), t, truth, report) for t in report["tasks"]]}


def _task(elements: tuple[str, ...], task: dict, truth: dict[str, str], report: dict) -> dict:
    """A task of ``report`` with its true % complete (every element it measures, as the site has it) and the
    distance of its measured % from it (None: the survey measured nothing of it)."""
    lengths = {e["id"]: e["length_m"] for e in report["elements"] if e.get("length_m")}
    true = percent_built(elements, truth, lengths).percent
    error = None if task["percent_complete"] is None or true is None else abs(task["percent_complete"] - true)
    return {k: task[k] for k in ("name", "built", "not_built", "not_observed", "percent_complete", "basis",
                                 "observed_share")} | {"truth": None if true is None else round(true, 1),
                                                       "error": error}
