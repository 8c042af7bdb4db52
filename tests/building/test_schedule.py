"""The schedule as plain values (bimnav.building.schedule): a summary task spans its subtasks' dates and
builds what they build; a task is found by id, Identification or name, and one not there is said."""

from __future__ import annotations

from datetime import datetime

import pytest

from bimnav.building.schedule import Schedule, Task, UnknownTaskError


def _schedule() -> Schedule:
    return Schedule("s", "S", (Task("a", "A", identification="1"),
                               Task("a1", "A1", datetime(2026, 3, 2), datetime(2026, 3, 6), "a", ("w1", "w2")),
                               Task("a2", "A2", datetime(2026, 3, 9), datetime(2026, 3, 20), "a", ("w3", "w1")),
                               Task("b", "B", datetime(2026, 3, 23), None, None, ("w4",))))


def test_a_summary_task_without_dates_spans_its_subtasks():
    schedule = _schedule()
    assert schedule.span("a") == (datetime(2026, 3, 2), datetime(2026, 3, 20))
    with pytest.raises(UnknownTaskError, match="no task called 'Z'"):
        schedule.task("Z")
    assert schedule.span("b") == (datetime(2026, 3, 23), None)


def test_a_summary_task_builds_what_its_subtasks_build_each_element_once():
    schedule = _schedule()
    assert schedule.elements_of("a") == ("w1", "w2", "w3")
    assert [t.id for t in schedule.nested("a")] == ["a1", "a2"]
    assert [t.id for t in schedule.subtasks(None)] == ["a", "b"]
    assert schedule.producer == {"w1": "a1", "w2": "a1", "w3": "a2", "w4": "b"}  # w1: the first task naming it


def test_a_task_is_found_by_id_identification_or_name_and_two_of_a_name_are_said():
    schedule = _schedule()
    assert schedule.task("1").id == "a" and schedule.task("A2").id == "a2" and schedule.task("b").name == "B"
    twice = Schedule("s", "S", (Task("x", "Murs"), Task("y", "Murs")))
    with pytest.raises(UnknownTaskError, match="2 tasks of 'S' are called 'Murs'"):
        twice.task("Murs")
