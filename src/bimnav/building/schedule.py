"""A construction schedule as plain values: the tasks of a building's work schedule (an IfcWorkSchedule of
the model, or a CSV beside it), their planned dates, their nesting and the elements each produces.

A :class:`Task` is keyed by its IfcTask's GlobalId (a task of a CSV by its ``id`` column, else its name);
its ``elements`` are the GlobalIds of the elements it builds. A summary task (one with subtasks) builds what
its subtasks build (:meth:`Schedule.elements_of`) and spans their dates where it has none of its own
(:meth:`Schedule.span`). Nothing here knows IFC: :mod:`bimnav.ifc.schedule` reads it.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from functools import cached_property

from bimnav.errors import BimnavError


class UnknownTaskError(BimnavError):
    """A task named that the schedule does not have."""


@dataclass(frozen=True)
class Task:
    """One task: ``start`` and ``finish`` are its planned dates (IfcTaskTime's ScheduleStart and
    ScheduleFinish; None where the schedule gives none), ``parent`` the task it is nested in."""

    id: str
    name: str
    start: datetime | None = None
    finish: datetime | None = None
    parent: str | None = None
    elements: tuple[str, ...] = ()  # GlobalIds of the elements it builds (its own, not its subtasks')
    identification: str = ""  # IFC's Identification: the schedule's own number for it ("A.1.2")

    @property
    def label(self) -> str:
        return self.name or self.identification or self.id


@dataclass(frozen=True)
class Schedule:
    """A work schedule: its tasks, parents before their subtasks; ``classes`` the IFC class of each element
    a task builds (``IfcWall``, ``IfcSlab``, …), by GlobalId."""

    id: str
    name: str
    tasks: tuple[Task, ...]
    classes: Mapping[str, str] = field(default_factory=dict, compare=False)
    source: str = "ifc"  # "ifc": the model's IfcWorkSchedule; "csv": a schedule file beside the model

    def task(self, key: str) -> Task:
        """The task whose id, Identification or name is ``key``."""
        for where in ("id", "identification", "name"):
            found = [t for t in self.tasks if getattr(t, where) == key]
            if len(found) == 1:
                return found[0]
            if len(found) > 1:
                raise UnknownTaskError(f"{len(found)} tasks of {self.name!r} are called {key!r}; give its id")
        raise UnknownTaskError(f"no task called {key!r} in the schedule {self.name!r}")

    @cached_property
    def _children(self) -> dict[str | None, tuple[Task, ...]]:
        children: dict[str | None, list[Task]] = {}
        for task in self.tasks:
            children.setdefault(task.parent, []).append(task)
        return {parent: tuple(tasks) for parent, tasks in children.items()}

    def subtasks(self, task_id: str | None) -> tuple[Task, ...]:
        """The tasks nested directly in ``task_id`` (None: the schedule's top-level tasks)."""
        return self._children.get(task_id, ())

    def nested(self, task_id: str) -> Iterator[Task]:
        """Every task under ``task_id``, at any depth, each before its own subtasks."""
        for child in self.subtasks(task_id):
            yield child
            yield from self.nested(child.id)

    def elements_of(self, task_id: str) -> tuple[str, ...]:
        """What the task builds with its subtasks, each element once, in the order the schedule gives them."""
        tasks = (self.task(task_id), *self.nested(task_id))
        return tuple(dict.fromkeys(e for t in tasks for e in t.elements))

    def span(self, task_id: str) -> tuple[datetime | None, datetime | None]:
        """The task's planned start and finish, each taken from its subtasks where it has none of its own
        (the earliest start, the latest finish)."""
        task = self.task(task_id)
        nested = [t for t in self.nested(task_id)]
        starts = [t.start for t in nested if t.start is not None]
        finishes = [t.finish for t in nested if t.finish is not None]
        return (task.start if task.start is not None else min(starts, default=None),
                task.finish if task.finish is not None else max(finishes, default=None))

    def planned_built(self, when: datetime) -> frozenset[str]:
        """The elements the plan has built by ``when``: all of a task's once it has finished, none before it
        starts, and in between the share of them (rounded down) that its time gone is of its duration, in
        the order the task gives them. A task without dates builds nothing."""
        built: set[str] = set()
        for task in self.tasks:
            start, finish = self.span(task.id)
            if start is None or finish is None or when < start:
                continue
            share = 1.0 if when >= finish else (when - start) / (finish - start)
            built.update(task.elements[:int(share * len(task.elements) + 1e-9)])
        return frozenset(built)

    def planned_percent(self, task_id: str, when: datetime) -> float:
        """The share (0–100) of what the task builds, with its subtasks, that the plan has built by ``when``
        (100 for a task that builds nothing, once it has finished; else 0)."""
        elements = self.elements_of(task_id)
        if not elements:
            finish = self.span(task_id)[1]
            return 100.0 if finish is not None and when >= finish else 0.0
        built = self.planned_built(when)
        return 100.0 * sum(e in built for e in elements) / len(elements)

    @cached_property
    def producer(self) -> dict[str, str]:
        """The task that builds each element, by its GlobalId (the first task naming it, where several do)."""
        found: dict[str, str] = {}
        for task in self.tasks:
            for element in task.elements:
                found.setdefault(element, task.id)
        return found
