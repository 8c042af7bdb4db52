"""Progress against the schedule back into IFC, in a copy that 4-D tools read (Bonsai's 4-D, Synchro,
``ifcopenshell.util.sequence``): each task's IfcTaskTime with its ActualStart and ActualFinish (when the
survey first saw its first element built; once all it judges stand, when it first saw the last), its
Completion (the % complete, as a ratio) and StatusTime (the survey's date), the task's Status
(``COMPLETED``, ``STARTED`` or ``NOT STARTED``), and on each scheduled element a ``BIMNAV_Progress`` property
set: its observed state, its task, the survey run and date, and when it was first seen built.

A schedule read from a CSV beside the model is written into the copy first, as an IfcWorkSchedule
(:func:`bimnav.ifc.schedule.write_schedule`), each task given a GlobalId of its own.
"""

from __future__ import annotations

import shutil
import uuid
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.pset
import ifcopenshell.api.sequence
import ifcopenshell.guid

from bimnav.building import Building
from bimnav.building.schedule import Schedule
from bimnav.errors import BimnavError
from bimnav.ifc.schedule import write_schedule
from bimnav.ifc.source import open_ifc

PSET = "BIMNAV_Progress"
NAMESPACE = uuid.UUID("0b7c9a2e-3f41-4c55-8d2e-6a1f9e4b7c30")  # a CSV task's GlobalId: uuid5 of this and its id


def write_progress(source: str | Path, target: str | Path, building: Building, report: dict) -> Path:
    """Copy ``source`` (the model ``building`` was read from) to ``target`` with ``report``'s progress
    (:func:`bimnav.app.services.progress.progress`) written in. The source file is never modified."""
    source, target = Path(source), Path(target)
    if source.resolve() == target.resolve():
        raise BimnavError(f"{target}: write the progress into a copy, not over the model itself")
    schedule = building.schedule
    if schedule is None:
        raise BimnavError(f"{source}: no construction schedule to write progress into")
    model = open_ifc(source)
    if model.schema == "IFC2X3":
        raise BimnavError(f"{source} is IFC2X3, whose tasks have no IfcTaskTime: the progress copy needs an IFC4 model")
    tasks = _tasks(model, schedule)
    date = datetime.fromisoformat(report["date"])
    for row in report["tasks"]:
        _task_progress(model, tasks[row["id"]], row, date)
    for element in report["elements"]:
        try:
            product = model.by_guid(element["id"])
        except RuntimeError:  # a schedule's element the model lacks
            continue
        properties = {"State": element["state"], "Task": tasks[element["task"]].Identification or element["task"],
                      "SurveyRun": int(report["run"]), "SurveyDate": report["date"]}
        if element["first_seen_built"]:
            properties["FirstSeenBuilt"] = element["first_seen_built"]
        pset = ifcopenshell.api.pset.add_pset(model, product=product, name=PSET)
        ifcopenshell.api.pset.edit_pset(model, pset=pset, properties=properties)
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(target.suffix + ".partial")
    model.write(str(partial))
    shutil.move(partial, target)  # a crash mid-write leaves no half file under the real name
    return target


def _tasks(model: ifcopenshell.file, schedule: Schedule) -> dict[str, ifcopenshell.entity_instance]:
    """The IfcTask of each of the schedule's tasks, by the task's id: the model's own, or, for a schedule
    read beside it, those written for it."""
    if schedule.source != "csv":
        return {task.id: model.by_guid(task.id) for task in schedule.tasks}
    ids = {task.id: ifcopenshell.guid.compress(uuid.uuid5(NAMESPACE, task.id).hex) for task in schedule.tasks}
    written = replace(schedule, id=ifcopenshell.guid.compress(uuid.uuid5(NAMESPACE, schedule.name).hex),
                      tasks=tuple(replace(t, id=ids[t.id], parent=ids[t.parent] if t.parent else None)
                                  for t in schedule.tasks))
    write_schedule(model, written)
    return {key: model.by_guid(guid) for key, guid in ids.items()}


def _task_progress(model: ifcopenshell.file, task: ifcopenshell.entity_instance, row: dict, date: datetime) -> None:
    time = task.TaskTime or ifcopenshell.api.sequence.add_task_time(model, task=task)
    attributes: dict = {"StatusTime": date}
    if row["actual_start"]:
        attributes["ActualStart"] = datetime.fromisoformat(row["actual_start"])
    if row["actual_finish"]:
        attributes["ActualFinish"] = datetime.fromisoformat(row["actual_finish"])
    if row["percent_complete"]:  # an IfcPositiveRatioMeasure: none at 0 %
        attributes["Completion"] = row["percent_complete"] / 100.0
    ifcopenshell.api.sequence.edit_task_time(model, task_time=time, attributes=attributes)
    task.Status = "COMPLETED" if row["actual_finish"] else "STARTED" if row["actual_start"] else "NOT STARTED"
