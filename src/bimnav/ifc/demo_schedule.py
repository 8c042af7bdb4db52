"""The demo building being built: its 4-D schedule written into the model, and the site week by week.

:func:`write_scheduled_demo` writes the demo (:func:`bimnav.ifc.demo.write_demo_building`) with the schedule
of :mod:`bimnav.building.demo_schedule` as an IfcWorkSchedule (:func:`bimnav.ifc.schedule.write_schedule`).
:func:`write_build_series` writes the site at the end of each week (Friday, 17:00) as ``week-01.ifc`` … : the
design less every scheduled element not yet built on site, at the site's own pace (the plan, less the tasks
that run late: :data:`bimnav.building.demo_schedule.LATE_DAYS`). A wall not yet built goes with its openings
and whatever fills them; a door not yet hung leaves its opening, a doorway. What stands keeps its GlobalId.
``truth.json`` beside them says, per week, each scheduled element's state (``built``: in that week's file;
``not_built``: not) and each task's true and planned % complete.
"""

from __future__ import annotations

import json
from dataclasses import replace
from datetime import datetime, timedelta
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.root

from bimnav.building import demo as layout
from bimnav.building import demo_schedule as plan
from bimnav.building.schedule import Schedule, Task
from bimnav.ifc.demo import _authored, _guid, write_demo_building
from bimnav.ifc.schedule import write_schedule
from bimnav.ifc.source import open_ifc

TRUTH = "truth.json"


def demo_schedule() -> Schedule:
    """The demo's schedule as the model keeps it: tasks and elements by their GlobalIds."""
    ids = {task.ident: _guid(f"IfcTask:{task.ident}") for task in plan.TASKS}
    tasks = tuple(Task(id=ids[t.ident], name=t.name, start=t.start, finish=t.finish,
                       parent=ids[t.parent] if t.parent else None, identification=t.ident,
                       elements=tuple(_guid(f"{cls}:{key}") for cls, key in t.elements))
                  for t in plan.TASKS)
    classes = {_guid(f"{cls}:{key}"): cls for t in plan.TASKS for cls, key in t.elements}
    return Schedule(id=_guid("IfcWorkSchedule:demo"), name=plan.SCHEDULE_NAME, tasks=tasks, classes=classes)


def site_pace() -> Schedule:
    """The schedule as the site keeps it: the plan, with the late tasks' dates moved on."""
    late = {_guid(f"IfcTask:{ident}"): timedelta(days=days) for ident, days in plan.LATE_DAYS.items()}
    return replace(demo_schedule(), tasks=tuple(
        replace(t, start=t.start + late[t.id], finish=t.finish + late[t.id])
        if t.id in late and t.start is not None and t.finish is not None else t
        for t in demo_schedule().tasks))


def week_end(week: int) -> datetime:
    """The end of week ``week`` of the schedule (1: the first): its Friday, at 17:00."""
    return plan.START + timedelta(weeks=week - 1, days=4, hours=8)


def write_scheduled_demo(path: str | Path, *, upper_floor: bool = False) -> Path:
    """Write the demo building with its 4-D schedule to ``path`` (IFC4); return the path."""
    path = write_demo_building(path, upper_floor=upper_floor)
    model = ifcopenshell.file.from_string(_authored(layout.WALLS, layout.SCENARIO, upper_floor))
    write_schedule(model, demo_schedule())
    model.write(str(path))
    return path


def write_build_series(folder: str | Path, weeks: int, *, upper_floor: bool = False) -> list[Path]:
    """Write the site at the end of each of the first ``weeks`` weeks into ``folder`` as ``week-01.ifc`` …,
    and ``truth.json``; return the weeks' files."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written, truth = [], []
    for week in range(1, weeks + 1):
        path = folder / f"week-{week:02d}.ifc"
        truth.append(write_week(path, week, upper_floor=upper_floor))
        written.append(path)
    (folder / TRUTH).write_text(json.dumps({"schedule": plan.SCHEDULE_NAME, "weeks": truth}, indent=1,
                                           ensure_ascii=False) + "\n", encoding="utf-8")
    return written


def write_week(path: str | Path, week: int, *, upper_floor: bool = False) -> dict:
    """Write the site at the end of week ``week`` to ``path``; return its truth (a week of ``truth.json``)."""
    schedule, when, path = demo_schedule(), week_end(week), Path(path)
    model = ifcopenshell.file.from_string(_authored(layout.WALLS, layout.SCENARIO, upper_floor))
    remove_elements(model, [e for e in schedule.producer if e not in site_pace().planned_built(when)])
    model.write(str(path))
    return _week_truth(week, when, path, model, schedule)


def write_without(source: str | Path, target: str | Path, ids: list[str]) -> Path:
    """Copy the model ``source`` to ``target`` less the elements ``ids`` (a site where they are not yet
    built: :func:`remove_elements`); return the copy's path."""
    model = open_ifc(source)
    remove_elements(model, ids)
    model.write(str(target))
    return Path(target)


def remove_elements(model: ifcopenshell.file, ids: list[str]) -> None:
    """Take the elements ``ids`` (GlobalIds) out of ``model``: a wall with its openings and what fills them
    (a site where they are not yet built)."""
    for global_id in ids:
        try:
            element = model.by_guid(global_id)
        except RuntimeError:  # gone with its wall
            continue
        for voids in list(getattr(element, "HasOpenings", ()) or ()):
            opening = voids.RelatedOpeningElement
            for fills in list(opening.HasFillings):
                ifcopenshell.api.root.remove_product(model, product=fills.RelatedBuildingElement)
            ifcopenshell.api.root.remove_product(model, product=opening)
        ifcopenshell.api.root.remove_product(model, product=element)


def _week_truth(week: int, when: datetime, path: Path, model: ifcopenshell.file, schedule: Schedule) -> dict:
    def present(global_id: str) -> bool:
        try:
            model.by_guid(global_id)
        except RuntimeError:
            return False
        return True

    states = {e: "built" if present(e) else "not_built" for e in schedule.producer}
    tasks = []
    for task in schedule.tasks:
        elements = schedule.elements_of(task.id)
        built = sum(states[e] == "built" for e in elements)
        tasks.append({"id": task.id, "identification": task.identification, "name": task.name,
                      "elements": len(elements), "built": built,
                      "percent_complete": round(100.0 * built / len(elements), 3) if elements else None,
                      "planned_percent": round(schedule.planned_percent(task.id, when), 3)})
    return {"week": week, "date": when.isoformat(), "file": path.name,
            "elements": [{"id": e, "class": schedule.classes[e], "state": s, "task": schedule.producer[e]}
                         for e, s in states.items()],
            "tasks": tasks}
