"""``bimnav progress -o DIR``'s BCF: a topic per task behind schedule on the survey's date, naming its
elements the survey saw not built, written as ``bimnav bcf`` writes its topics (:mod:`bimnav.app.exports.bcf`:
a viewpoint above them, their GlobalIds as the selected components, a snapshot of the map around them).

A late task's topic has a GUID of its own for the task and the schedule (the same from report to report),
so that a BIM tool that imports the next week's file finds the topic it already holds.
"""

from __future__ import annotations

import uuid
from collections import Counter
from datetime import datetime
from pathlib import Path

from shapely.ops import unary_union

from bimnav.app.exports.bcf import MIN_HALF_WIDTH_M, Finding, TopicHistory, elevation_m, write_bcf
from bimnav.app.sanitize import shown
from bimnav.building import Building
from bimnav.navigation import Site
from bimnav.navigation.element_state import NOT_BUILT

FILE_NAME = "progress.bcf"
NAMESPACE = uuid.UUID("6f1c2b0e-5d7a-4b8e-9a43-2f6d1e0c9b57")  # a late task's topic GUID: uuid5 of this and the task


def write_progress_bcf(path: str | Path, site: Site, report: dict) -> list[Finding]:
    """Write a topic per task ``report`` (:func:`bimnav.app.services.progress.progress`) has behind to
    ``path`` as BCF 3.0; the topics written."""
    findings = late_findings(site.building, report)
    write_bcf(path, site, findings, project_name=f"{site.building.name or 'bimnav survey'}: progress",
              project_id=str(uuid.uuid5(NAMESPACE, f"project {report['schedule']}")))
    return findings


def late_findings(building: Building, report: dict) -> list[Finding]:
    """A finding per task behind in ``report``: its elements not built (with its subtasks'), where they stand."""
    shapes = {e.id: (e.name, e.storey, e.footprint) for group in (building.walls, building.columns,
                                                                   building.windows, building.doors) for e in group}
    schedule = building.schedule
    not_built = {e["id"] for e in report["elements"] if e["state"] == NOT_BUILT}
    findings = []
    for task in report["tasks"]:
        if not task["behind"] or schedule is None:
            continue
        missing = [e for e in schedule.elements_of(task["id"]) if e in not_built and e in shapes]
        storeys = Counter(shapes[e][1] for e in missing)
        storey = storeys.most_common(1)[0][0] if storeys else None
        here = [e for e in missing if shapes[e][1] == storey]
        area = unary_union([shapes[e][2] for e in here]) if here else None
        x, y = (area.centroid.x, area.centroid.y) if area is not None else (0.0, 0.0)
        x0, y0, x1, y1 = area.bounds if area is not None else (x, y, x, y)
        label = f"{task['identification']} {task['name']}".strip()
        names = ", ".join(f"{shown(shapes[e][0]) or e} ({e})" for e in missing)
        description = (f"Task {shown(label)} (planned {task['planned_start']} to {task['planned_finish']}) is behind "
                       f"on {report['date']}: survey run {report['run']} saw {task['percent_complete']:.0f} % of the "
                       f"length of its walls and columns built ({_basis(task)}), where the plan has "
                       f"{task['planned_percent']:.0f} % of the task built. {task['built']} built, "
                       f"{task['not_built']} not built, {task['not_observed']} not observed, "
                       f"{task['not_judged']} not judged. Not built: {names}.")
        guid = str(uuid.uuid5(NAMESPACE, f"{report['schedule']}/{task['id']}"))
        findings.append(Finding(
            "late", f"Behind schedule: {shown(label)}", description, tuple(missing), storey, x, y,
            elevation_m(building, storey), half_width_m=max(MIN_HALF_WIDTH_M, max(x1 - x0, y1 - y0) / 2 + 1.5),
            history=TopicHistory(guid, "Open", _seconds(report["date"]), _seconds(report["date"]))))
    return findings


def _seconds(iso: str) -> float:
    return datetime.fromisoformat(iso).timestamp()


def _basis(task: dict) -> str:
    """What a late task's % was measured on, in words."""
    if task.get("basis") == "extrapolated":
        return f"from the {100 * task['observed_share']:.0f} % of that length it saw"
    return "all of it seen"
