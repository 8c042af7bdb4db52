"""The progress written into a copy of the model (bimnav.ifc.progress_out), read back with
``ifcopenshell.util.sequence``: after three runs of the scheduled demo (weeks 3, 5 and 7 of its build
series, each element as that week's file has it), each task's actual start is the first of those weeks
whose file has one of its elements, its actual finish the first whose file has all it judges; each element
carries its state; the model itself is left as it was. A schedule given beside the model (a CSV) is
written into the copy as an IfcWorkSchedule with its dates."""

from __future__ import annotations

import shutil
from datetime import date, datetime

import ifcopenshell
import ifcopenshell.util.element
import ifcopenshell.util.sequence
import pytest

from bimnav.app.services.progress import progress
from bimnav.errors import BimnavError
from bimnav.ifc import load_building
from bimnav.ifc.progress_out import PSET, write_progress
from progress_weeks import JUDGED, recorded_runs


def test_the_copy_holds_each_task_s_actual_dates_and_each_element_s_state(tmp_path_factory, tmp_path):
    design, building, runs, truths = recorded_runs(tmp_path_factory)
    report = progress(building, runs[-1], None, runs)
    before = design.read_bytes()
    copy = write_progress(design, tmp_path / "progress.ifc", building, report)
    assert design.read_bytes() == before
    glass = {w.id for w in building.walls if w.is_glass}
    judged = {e["id"] for e in truths[0]["elements"] if e["class"] in JUDGED and e["id"] not in glass}
    built = [(datetime.fromisoformat(t["date"]), {e["id"] for e in t["elements"] if e["state"] == "built"})
             for t in truths]
    model = ifcopenshell.open(str(copy))
    schedule = building.schedule
    dated = 0
    for task in schedule.tasks:
        if schedule.subtasks(task.id):
            continue
        mine = [e for e in task.elements if e in judged]
        start = next((when for when, up in built if any(e in up for e in mine)), None)
        finish = next((when for when, up in built if mine and all(e in up for e in mine)), None)
        entity = model.by_guid(task.id)
        assert ifcopenshell.util.sequence.derive_date(entity, "ActualStart") == (start or None), task.identification
        assert ifcopenshell.util.sequence.derive_date(entity, "ActualFinish") == (finish or None), task.identification
        dated += start is not None
    assert dated == 5  # GO.1, GO.2, FA.1 (its mullions), CL.1, CL.2 (late, begun in week 7)
    expected = {e["id"]: e["state"] if e["id"] in judged else "not_judged" for e in truths[-1]["elements"]}
    for element, state in expected.items():
        assert ifcopenshell.util.element.get_psets(model.by_guid(element))[PSET]["State"] == state


def test_a_schedule_beside_the_model_is_written_into_the_copy(demo_ifc, tmp_path):
    path = tmp_path / "design.ifc"
    shutil.copy(demo_ifc, path)
    walls = [w.GlobalId for w in ifcopenshell.open(str(path)).by_type("IfcWall")][:3]
    (tmp_path / "design.schedule.csv").write_text(
        "id,task,start,finish,elements\n"
        f"A,Murs nord,2026-03-02,2026-03-06,{walls[0]} {walls[1]}\nB,Murs sud,2026-03-09,2026-03-13,{walls[2]}\n",
        encoding="utf-8")
    building = load_building(path)
    seen = {walls[0]: "built", walls[1]: "built", walls[2]: "not_built"}
    run = {"run": 1, "started_s": 0.0, "finished_s": datetime(2026, 3, 10, 17).timestamp(),
           "record": {"element_states": {e: {"state": s, "evidence": {}} for e, s in seen.items()}}}
    copy = write_progress(path, tmp_path / "copy.ifc", building, progress(building, run, None, [run]))
    model = ifcopenshell.open(str(copy))
    (work,) = model.by_type("IfcWorkSchedule")
    tasks = {t.Name: t for t in ifcopenshell.util.sequence.get_work_schedule_tasks(work)}
    assert set(tasks) == {"Murs nord", "Murs sud"}
    assert ifcopenshell.util.sequence.derive_date(tasks["Murs nord"], "ActualFinish") == datetime(2026, 3, 10, 17)
    # the plan's day (IfcOpenShell starts a task given by its day at 09:00)
    assert ifcopenshell.util.sequence.derive_date(tasks["Murs nord"], "ScheduleStart").date() == date(2026, 3, 2)
    assert ifcopenshell.util.sequence.derive_date(tasks["Murs sud"], "ActualStart") is None
    assert tasks["Murs sud"].Status == "NOT STARTED" and tasks["Murs nord"].Status == "COMPLETED"
    assert [p.Name for p in ifcopenshell.util.sequence.get_task_outputs(tasks["Murs sud"])] == [
        model.by_guid(walls[2]).Name]
    with pytest.raises(BimnavError, match="into a copy, not over the model itself"):
        write_progress(path, path, building, progress(building, run, None, [run]))
