"""The construction schedule of a model (:class:`bimnav.building.schedule.Schedule`): its IfcWorkSchedule,
read with ``ifcopenshell.util.sequence``, or a schedule file beside it (:mod:`bimnav.ifc.schedule_csv`).

What the model says, and how it is read:

- the work schedule: the model's IfcWorkSchedule of PredefinedType PLANNED, else its first; the others
  (a BASELINE copy, say) are named in a note;
- its tasks: the IfcTasks it controls and, at any depth, the tasks nested in them (IfcRelNests), with
  their Name, Identification, and their IfcTaskTime's ScheduleStart and ScheduleFinish;
- the elements each task builds: its outputs (IfcRelAssignsToProduct, as ``ifcopenshell.api.sequence.
  assign_product`` writes them and 4-D tools read them), else, for a task with no outputs, the products
  assigned to it by IfcRelAssignsToProcess (as several exporters write them).

:func:`write_schedule` writes a schedule the same way (the demo building's 4-D schedule).
"""

from __future__ import annotations

from collections.abc import Iterable
from datetime import datetime
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.sequence

from bimnav.building.schedule import Schedule, Task
from bimnav.ifc.schedule_csv import read_schedule_csv, schedule_csv_path


def read_schedule(model: ifcopenshell.file, path: Path | None, notes: list[str]) -> Schedule | None:
    """The schedule of ``model``: the CSV beside ``path`` where there is one (it then replaces the model's
    own, said in a note), else the model's work schedule; None where neither is. Unreadable dates and
    elements the model lacks are notes."""
    csv = schedule_csv_path(path) if path is not None else None
    schedules = list(model.by_type("IfcWorkSchedule")) if model.schema != "IFC2X3" else []
    if csv is not None and csv.is_file():
        if schedules:
            notes.append(f"the schedule beside the model ({csv.name}) is read in place of its IfcWorkSchedule")
        return read_schedule_csv(csv, model, notes)
    if not schedules:
        return None
    chosen = next((s for s in schedules if s.PredefinedType == "PLANNED"), schedules[0])
    others = [s for s in schedules if s != chosen]
    if others:
        notes.append(f"the model has {len(schedules)} work schedules; read {_name(chosen)!r}, not "
                     + ", ".join(repr(_name(s)) for s in others))
    tasks: list[Task] = []
    classes: dict[str, str] = {}
    for root in ifcopenshell.util.sequence.get_root_tasks(chosen):
        _read_task(root, None, tasks, classes, notes)
    return Schedule(id=chosen.GlobalId, name=_name(chosen), tasks=tuple(tasks), classes=classes, source="ifc")


def _read_task(task: ifcopenshell.entity_instance, parent: str | None, tasks: list[Task],
               classes: dict[str, str], notes: list[str]) -> None:
    if any(t.id == task.GlobalId for t in tasks):  # nested twice: read once
        return
    start = finish = None
    time = task.TaskTime
    if time is not None:
        start = _date(time.ScheduleStart, task, "ScheduleStart", notes)
        finish = _date(time.ScheduleFinish, task, "ScheduleFinish", notes)
    products = ifcopenshell.util.sequence.get_task_outputs(task) or ifcopenshell.util.sequence.get_task_inputs(task)
    built = sorted((p for p in products if getattr(p, "GlobalId", None)), key=lambda p: p.id())
    classes.update((p.GlobalId, p.is_a()) for p in built)
    tasks.append(Task(id=task.GlobalId, name=task.Name or "", start=start, finish=finish, parent=parent,
                      elements=tuple(p.GlobalId for p in built), identification=task.Identification or ""))
    for child in ifcopenshell.util.sequence.get_nested_tasks(task):
        _read_task(child, task.GlobalId, tasks, classes, notes)


def _date(value: str | None, task: ifcopenshell.entity_instance, attribute: str, notes: list[str]) -> datetime | None:
    if not value:
        return None
    try:
        return datetime.fromisoformat(str(value))
    except ValueError:
        notes.append(f"IfcTask {task.Name or task.GlobalId!r}: its {attribute} {value!r} is no date; ignored")
        return None


def _name(schedule: ifcopenshell.entity_instance) -> str:
    return str(schedule.Name or schedule.GlobalId)


def write_schedule(model: ifcopenshell.file, schedule: Schedule) -> ifcopenshell.entity_instance:
    """Write ``schedule`` into ``model`` as an IfcWorkSchedule (PLANNED) of IfcTasks with their IfcTaskTime,
    nested as it nests them, each task's elements its outputs; its tasks' ids become their GlobalIds. An
    element the model lacks is left out. Returns the IfcWorkSchedule."""
    import ifcopenshell.api.sequence  # half a second of imports, which reading a model does without

    work = ifcopenshell.api.sequence.add_work_schedule(model, name=schedule.name, predefined_type="PLANNED")
    if schedule.id:
        work.GlobalId = schedule.id
    written: dict[str, ifcopenshell.entity_instance] = {}
    for task in schedule.tasks:
        parent = written.get(task.parent) if task.parent is not None else None
        entity = ifcopenshell.api.sequence.add_task(
            model, work_schedule=None if parent is not None else work, parent_task=parent, name=task.name,
            identification=task.identification or None, predefined_type="CONSTRUCTION")
        entity.GlobalId = task.id
        written[task.id] = entity
        if task.start is not None or task.finish is not None:
            time = ifcopenshell.api.sequence.add_task_time(model, task=entity)
            ifcopenshell.api.sequence.edit_task_time(model, task_time=time, attributes=_times(task))
        for product in _products(model, task.elements):
            ifcopenshell.api.sequence.assign_product(model, relating_product=product, related_object=entity)
    return work


def _times(task: Task) -> dict[str, datetime]:
    times = {}
    if task.start is not None:
        times["ScheduleStart"] = task.start
    if task.finish is not None:
        times["ScheduleFinish"] = task.finish
    return times


def _products(model: ifcopenshell.file, ids: Iterable[str]) -> list[ifcopenshell.entity_instance]:
    found = []
    for global_id in ids:
        try:
            found.append(model.by_guid(global_id))
        except RuntimeError:  # not in this model
            continue
    return found
