"""The construction schedule of a model (bimnav.ifc.schedule): an IFC4 work schedule written here with
``ifcopenshell.api.sequence`` reads back as written (names, dates, nesting, the elements each task builds);
one written by bimnav reads back with ``ifcopenshell.util.sequence``."""

from __future__ import annotations

from datetime import datetime

import ifcopenshell
import ifcopenshell.api.root
import ifcopenshell.api.sequence as sequence
import ifcopenshell.util.sequence

from bimnav.ifc.schedule import read_schedule, write_schedule

# what the test writes: (name, identification, parent, start, finish, walls it builds); at 09:00 and 17:00,
# the hours ifcopenshell.api.sequence.edit_task_time gives a working day's start and finish
WRITTEN = [
    ("Gros oeuvre", "A", None, "2026-03-02T09:00:00", "2026-03-27T17:00:00", ()),
    ("Murs zone nord", "A.1", "A", "2026-03-02T09:00:00", "2026-03-13T17:00:00", ("W1", "W2")),
    ("Murs zone sud", "A.2", "A", "2026-03-16T09:00:00", "2026-03-27T17:00:00", ("W3",)),
    ("Cloisons", "B", None, "2026-03-30T09:00:00", None, ("W4",)),
]


def _model() -> ifcopenshell.file:
    model = ifcopenshell.file(schema="IFC4")
    ifcopenshell.api.root.create_entity(model, ifc_class="IfcProject", name="P")  # the schedule's context
    return model


def _model_with_schedule():
    """An IFC4 model of four walls and the schedule of WRITTEN, by ifcopenshell's API; the walls by name."""
    model = _model()
    walls = {name: ifcopenshell.api.root.create_entity(model, ifc_class="IfcWall", name=name)
             for name in ("W1", "W2", "W3", "W4")}
    work = sequence.add_work_schedule(model, name="Planning chantier", predefined_type="PLANNED")
    tasks = {}
    for name, ident, parent, start, finish, built in WRITTEN:
        task = sequence.add_task(model, work_schedule=None if parent else work,
                                 parent_task=tasks.get(parent), name=name, identification=ident)
        time = sequence.add_task_time(model, task=task)
        sequence.edit_task_time(model, task_time=time,
                                attributes={"ScheduleStart": start} | ({"ScheduleFinish": finish} if finish else {}))
        for wall in built:
            sequence.assign_product(model, relating_product=walls[wall], related_object=task)
        tasks[ident] = task
    return model, walls, tasks


def test_a_work_schedule_written_with_ifcopenshell_reads_back_as_written():
    model, walls, tasks = _model_with_schedule()
    notes: list[str] = []
    schedule = read_schedule(model, None, notes)
    assert notes == [] and schedule is not None and schedule.name == "Planning chantier"
    assert schedule.source == "ifc"
    assert len(schedule.tasks) == len(WRITTEN)
    for name, ident, parent, start, finish, built in WRITTEN:
        task = schedule.task(ident)
        assert task.id == tasks[ident].GlobalId and task.name == name
        assert task.parent == (tasks[parent].GlobalId if parent else None)
        assert task.start == datetime.fromisoformat(start)
        assert tasks[ident].TaskTime.ScheduleStart == start  # as the file holds it
        assert task.finish == (datetime.fromisoformat(finish) if finish else None)
        assert set(task.elements) == {walls[w].GlobalId for w in built}
    assert all(schedule.classes[w.GlobalId] == "IfcWall" for w in walls.values())
    # the summary task builds what its subtasks build, and the schedule nests them under it
    summary = schedule.task("A").id
    assert set(schedule.elements_of(summary)) == {walls[w].GlobalId for w in ("W1", "W2", "W3")}
    assert [t.identification for t in schedule.subtasks(None)] == ["A", "B"]
    assert schedule.producer[walls["W3"].GlobalId] == schedule.task("A.2").id


def test_products_assigned_to_a_task_by_assigns_to_process_are_what_it_builds_where_it_has_no_outputs():
    model = _model()
    column = ifcopenshell.api.root.create_entity(model, ifc_class="IfcColumn", name="C1")
    work = sequence.add_work_schedule(model, name="S")
    task = sequence.add_task(model, work_schedule=work, name="Poteaux")
    sequence.assign_process(model, relating_process=task, related_object=column)
    schedule = read_schedule(model, None, [])
    assert schedule is not None and schedule.task("Poteaux").elements == (column.GlobalId,)
    assert schedule.classes == {column.GlobalId: "IfcColumn"}
    assert schedule.task("Poteaux").start is None and schedule.span(schedule.task("Poteaux").id) == (None, None)


def test_bimnav_writes_a_schedule_that_ifcopenshell_reads_and_bimnav_reads_back():
    model, walls, _ = _model_with_schedule()
    first = read_schedule(model, None, [])
    assert first is not None
    copy = _model()
    for wall in walls.values():
        copy.add(wall)
    written = write_schedule(copy, first)
    tasks = list(ifcopenshell.util.sequence.get_work_schedule_tasks(written))
    assert sorted(t.Name for t in tasks) == sorted(w[0] for w in WRITTEN)
    nested = next(t for t in tasks if t.Identification == "A")
    assert {t.Name for t in ifcopenshell.util.sequence.get_nested_tasks(nested)} == {"Murs zone nord", "Murs zone sud"}
    north = next(t for t in tasks if t.Identification == "A.1")
    assert {p.Name for p in ifcopenshell.util.sequence.get_task_outputs(north)} == {"W1", "W2"}
    assert read_schedule(copy, None, []) == first
