"""Progress against the schedule, from one survey run's record: each scheduled element's observed state,
and per task the elements built, not built and not observed, its % complete, its plan's, and whether it is
behind on the survey's date (see docs/progress.md).

A task's ``percent_complete`` is the share of its work done, measured on its elements (with its subtasks')
that a survey can say built or not built (opaque walls, partitions and columns, each weighing its length:
:mod:`bimnav.building.progress_basis`): the length built of those the run observed over the length observed.
Where some were not observed the % stands for them too (``basis``: ``extrapolated``, else ``observed``), and
``observed_share`` says how much of the measured length the run saw; glass, doors, mullions and what a lidar
does not see count in no %, and a task none of whose measured elements was observed has none (null).
``planned_percent`` is the share of all its elements the plan has built by the date
(:meth:`bimnav.building.schedule.Schedule.planned_built`). A task is ``behind`` when its ``percent_complete``
is below the plan's share, by length, of the very elements it was measured on.

A task's ``actual_start`` is when the first of its elements was first seen built; its ``actual_finish``, once
every element of it a survey judges is built in the run, when the last of them was first seen built (null
before, and for a task a survey judges nothing of).
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime

from bimnav.building import Building
from bimnav.building.progress_basis import measured_lengths, percent_built
from bimnav.errors import BimnavError
from bimnav.navigation.element_state import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED

JUDGED_CLASSES = {"IfcWall", "IfcWallStandardCase", "IfcColumn", "IfcMember", "IfcPlate", "IfcCurtainWall",
                  "IfcDoor", "IfcWindow"}  # what a survey's observer looks at (of those, glass and doors: not judged)


def select_run(runs: list[dict], number: int | None) -> dict:
    """The survey run ``number`` of the site state's ``runs`` (None: the last)."""
    if not runs:
        raise BimnavError("the site state has no survey run yet: run bimnav survey first")
    if number is None:
        return runs[-1]
    for run in runs:
        if run["run"] == number:
            return run
    raise BimnavError(f"--run {number}: no survey run {number} in the site state (its runs: "
                      f"{', '.join(str(r['run']) for r in runs)})")


def element_state(building: Building, element: str, seen: dict[str, dict]) -> str:
    """The state of ``element`` in a run that saw ``seen``: what it said; else, for what the survey looks at,
    not observed (its storey was not driven, or nothing of it was seen); else not judged."""
    if element in seen:
        return str(seen[element]["state"])
    schedule = building.schedule
    cls = schedule.classes.get(element, "") if schedule is not None else ""
    return NOT_OBSERVED if cls in JUDGED_CLASSES else NOT_JUDGED


def progress(building: Building, run: dict, when: datetime | None = None, runs: Sequence[dict] = ()) -> dict:
    """The progress report of ``run`` (a site state's survey run) on ``when`` (default: when it finished);
    each element's ``first_seen_built`` is when the first of ``runs`` up to ``run`` that saw it built ended
    (ISO 8601; null: none did)."""
    schedule = building.schedule
    if schedule is None:
        raise BimnavError(f"{building.name or 'the model'} has no construction schedule (an IfcWorkSchedule, or "
                          "a .schedule.csv beside it): there is nothing to measure progress against")
    record = run["record"]
    if "element_states" not in record:
        raise BimnavError(f"survey run {run['run']} has no element states (it was recorded by a bimnav before "
                          "they were kept, or for a model without a schedule): survey again")
    when = when or datetime.fromtimestamp(run["finished_s"])
    seen = record["element_states"]
    states = {e: element_state(building, e, seen) for e in schedule.producer}
    planned = schedule.planned_built(when)
    lengths = measured_lengths(building)
    tasks = []
    for task in schedule.tasks:
        elements = schedule.elements_of(task.id)
        count = {state: sum(states[e] == state for e in elements) for state in (BUILT, NOT_BUILT, NOT_OBSERVED,
                                                                               NOT_JUDGED)}
        measured = percent_built(elements, states, lengths)
        percent = measured.percent
        looked = [e for e in elements if e in lengths and states[e] in (BUILT, NOT_BUILT)]
        plan_looked = percent_built(looked, {e: BUILT if e in planned else NOT_BUILT for e in looked}, lengths)
        start, finish = schedule.span(task.id)
        tasks.append({
            "id": task.id, "identification": task.identification, "name": task.name, "parent": task.parent,
            "planned_start": start and start.isoformat(), "planned_finish": finish and finish.isoformat(),
            "elements": len(elements), "built": count[BUILT], "not_built": count[NOT_BUILT],
            "not_observed": count[NOT_OBSERVED], "not_judged": count[NOT_JUDGED],
            "percent_complete": None if percent is None else round(percent, 1), "basis": measured.basis,
            "measured": measured.measured, "observed_share": _round(measured.observed_share, 3),
            "planned_percent": round(schedule.planned_percent(task.id, when), 1),
            "behind": percent is not None and percent < (plan_looked.percent or 0.0) - 1e-9,
        })
    first = first_seen_built([r for r in runs if r["run"] <= run["run"]] or [run])
    for row in tasks:
        row.update(_actual(schedule.elements_of(str(row["id"])), states, first))
    return {"run": run["run"], "date": when.isoformat(timespec="seconds"), "schedule": schedule.name,
            "elements": [{"id": e, "class": schedule.classes.get(e, ""), "state": states[e],
                          "task": schedule.producer[e], "length_m": _length(lengths, e),
                          "first_seen_built": first.get(e)} for e in schedule.producer],
            "tasks": tasks}


def _actual(elements: Sequence[str], states: dict[str, str], first: dict[str, str]) -> dict[str, str | None]:
    """A task's actual start and finish (ISO 8601, or None) from its ``elements``' states and first sightings."""
    seen = sorted(first[e] for e in elements if e in first)
    judged = [e for e in elements if states[e] != NOT_JUDGED]
    done = bool(judged) and all(states[e] == BUILT and e in first for e in judged)
    return {"actual_start": seen[0] if seen else None, "actual_finish": seen[-1] if done else None}


def _length(lengths: dict[str, float], element: str) -> float | None:
    """The length ``element`` weighs in its task's % (m, to the cm), or None: it counts in none."""
    return _round(lengths.get(element), 2)


def _round(value: float | None, digits: int) -> float | None:
    return None if value is None else round(value, digits)


def first_seen_built(runs: list[dict]) -> dict[str, str]:
    """When each element was first seen built: the end of the first of ``runs`` whose record says so."""
    first: dict[str, str] = {}
    for run in sorted(runs, key=lambda r: r["run"]):
        for element, seen in run["record"].get("element_states", {}).items():
            if seen["state"] == BUILT and element not in first:
                first[element] = datetime.fromtimestamp(run["finished_s"]).isoformat(timespec="seconds")
    return first
