"""The scheduled demo as three survey runs would have seen it, for the tests of what ``bimnav progress``
writes: the design, and a site state whose runs end on the Fridays of weeks 3, 5 and 7 of the build series,
each element's state as that week's file has it for what a lidar judges (walls, columns, mullions; glass and
doors not judged). The truth of each week is returned with them, to check the outputs against. Made once a
test process: the tests only read them."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from bimnav.ifc import load_building
from bimnav.ifc.demo_schedule import write_scheduled_demo, write_week
from bimnav.navigation import SiteStore

WEEKS = (3, 5, 7)
JUDGED = {"IfcWall", "IfcColumn", "IfcMember"}
_made: list[tuple[Path, Path, list[dict]]] = []


def record_weeks(tmp_path_factory) -> tuple[Path, Path, list[dict]]:
    """The design, the site state of the three runs, and each week's truth (``truth.json``'s week)."""
    if not _made:
        _made.append(_record(tmp_path_factory.mktemp("progress-weeks")))
    return _made[0]


def recorded_runs(tmp_path_factory):
    """:func:`record_weeks`'s design, read, with the runs its site state holds and the truths:
    ``(design path, building, runs, truths)``."""
    design, state, truths = record_weeks(tmp_path_factory)
    store = SiteStore(state)
    try:
        runs = store.survey_runs()
    finally:
        store.close()
    return design, load_building(design), runs, truths


def _record(folder: Path) -> tuple[Path, Path, list[dict]]:
    design = write_scheduled_demo(folder / "design.ifc")
    glass = {w.id for w in load_building(design).walls if w.is_glass}
    store = SiteStore(folder / "site.db")
    truths = []
    for week in WEEKS:
        truth = write_week(folder / f"week-{week:02d}.ifc", week)
        states = {e["id"]: {"state": e["state"] if e["class"] in JUDGED and e["id"] not in glass else "not_judged",
                            "evidence": {}} for e in truth["elements"]}
        end_s = datetime.fromisoformat(truth["date"]).timestamp()
        store.record_survey_run(end_s - 3600.0, end_s, {"rooms": [], "element_states": states})
        truths.append(truth)
    store.close()
    return design, folder / "site.db", truths


def judged_built(truth: dict, glass: set[str]) -> set[str]:
    """The elements of ``truth`` the runs above saw built."""
    return {e["id"] for e in truth["elements"]
            if e["state"] == "built" and e["class"] in JUDGED and e["id"] not in glass}
