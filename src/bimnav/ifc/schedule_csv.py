"""A schedule given beside the model: ``DESIGN.schedule.csv`` next to ``DESIGN.ifc``.

One row a task, with a header naming its columns: ``task`` (its name), ``start`` and ``finish`` (ISO dates,
``2026-03-02`` or ``2026-03-02T08:00``; either may be empty) and ``elements`` (the GlobalIds of the elements
it builds, separated by spaces or ``;``); optionally ``id`` (default: the task's name) and ``parent`` (the id
of the task it is nested in, given on an earlier row). A GlobalId the model lacks is a note and left out; a
file that cannot be read as such a schedule is an error naming the file, its line and what is wrong.
"""

from __future__ import annotations

import csv
import re
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

from bimnav.building.schedule import Schedule, Task
from bimnav.errors import BimnavError

if TYPE_CHECKING:
    import ifcopenshell

COLUMNS = ("task", "start", "finish", "elements")


def schedule_csv_path(model: Path) -> Path:
    """Where the schedule of the model at ``model`` is kept beside it."""
    return model.with_name(f"{model.stem}.schedule.csv")


def read_schedule_csv(path: Path, model: ifcopenshell.file, notes: list[str]) -> Schedule:
    """The schedule in the CSV at ``path`` for ``model`` (see the module's text)."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as stream:
            rows = list(csv.DictReader(stream))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise BimnavError(f"{path}: the schedule cannot be read ({exc})") from exc
    header = set(rows[0]) if rows else set()
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise BimnavError(f"{path}: the schedule has no column {', '.join(map(repr, missing))} "
                          f"(it needs {', '.join(COLUMNS)} in its first line)")
    tasks: list[Task] = []
    classes: dict[str, str] = {}
    unknown: list[str] = []
    for line, row in enumerate(rows, start=2):
        name = (row.get("task") or "").strip()
        task_id = (row.get("id") or "").strip() or name
        if not task_id:
            raise BimnavError(f"{path}, line {line}: a task with no name")
        if any(t.id == task_id for t in tasks):
            raise BimnavError(f"{path}, line {line}: a second task {task_id!r} (give each an id of its own)")
        parent = (row.get("parent") or "").strip() or None
        if parent is not None and not any(t.id == parent for t in tasks):
            raise BimnavError(f"{path}, line {line}: its parent {parent!r} is no task of an earlier line")
        elements = []
        for global_id in re.split(r"[\s;]+", (row.get("elements") or "").strip()):
            if not global_id:
                continue
            try:
                product = model.by_guid(global_id)
            except RuntimeError:
                unknown.append(global_id)
                continue
            classes[global_id] = product.is_a()
            elements.append(global_id)
        tasks.append(Task(id=task_id, name=name, start=_date(path, line, row, "start"),
                          finish=_date(path, line, row, "finish"), parent=parent, elements=tuple(elements)))
    if unknown:
        notes.append(f"{path.name}: {len(unknown)} GlobalIds are no element of the model (left out): "
                     + ", ".join(unknown[:5]) + (" …" if len(unknown) > 5 else ""))
    return Schedule(id=path.name, name=path.stem, tasks=tuple(tasks), classes=classes, source="csv")


def _date(path: Path, line: int, row: dict, column: str) -> datetime | None:
    text = (row.get(column) or "").strip()
    if not text:
        return None
    try:
        return datetime.fromisoformat(text)
    except ValueError:
        raise BimnavError(f"{path}, line {line}: its {column} {text!r} is no date (write it 2026-03-02)") from None
