"""A schedule given beside the model (bimnav.ifc.schedule_csv): ``DESIGN.schedule.csv`` next to
``DESIGN.ifc`` replaces the model's own, its GlobalIds checked against the model; one that cannot be read is
one error naming the file and the line."""

from __future__ import annotations

import shutil
from datetime import datetime

import ifcopenshell
import ifcopenshell.api.sequence as sequence
import pytest

from bimnav.errors import BimnavError
from bimnav.ifc import load_building


def test_the_schedule_comes_with_the_building_and_a_csv_beside_the_model_replaces_it(demo_ifc, tmp_path):
    path = tmp_path / "design.ifc"
    shutil.copy(demo_ifc, path)
    model = ifcopenshell.open(str(path))
    walls = [w for w in model.by_type("IfcWall")][:3]
    work = sequence.add_work_schedule(model, name="Planning")
    task = sequence.add_task(model, work_schedule=work, name="Murs")
    for wall in walls:
        sequence.assign_product(model, relating_product=wall, related_object=task)
    model.write(str(path))
    building = load_building(path)
    assert building.schedule is not None and building.schedule.task("Murs").elements == tuple(
        sorted((w.GlobalId for w in walls), key=lambda g: model.by_guid(g).id()))
    (tmp_path / "design.schedule.csv").write_text(
        "task,start,finish,elements\n"
        f"Murs nord,2026-03-02,2026-03-06,{walls[0].GlobalId} {walls[1].GlobalId}\n"
        f"Murs sud,2026-03-09,,{walls[2].GlobalId};NOTAGLOBALID0000000000\n", encoding="utf-8")
    beside = load_building(path)  # the CSV is part of what is read: not the cached building without it
    assert beside.schedule is not None and beside.schedule.source == "csv"
    assert [(t.name, t.start, t.finish) for t in beside.schedule.tasks] == [
        ("Murs nord", datetime(2026, 3, 2), datetime(2026, 3, 6)), ("Murs sud", datetime(2026, 3, 9), None)]
    assert beside.schedule.task("Murs sud").elements == (walls[2].GlobalId,)
    assert any("1 GlobalIds are no element of the model" in w for w in beside.warnings)
    assert any("read in place of its IfcWorkSchedule" in w for w in beside.warnings)


@pytest.mark.parametrize(("text", "message"), [
    ("task,start\nA,2026-03-02\n", "no column 'finish', 'elements'"),
    ("task,start,finish,elements\nA,2 March,,\n", "line 2: its start '2 March' is no date"),
    ("task,start,finish,elements,parent\nA,,,,B\n", "line 2: its parent 'B' is no task of an earlier line"),
    ("task,start,finish,elements\nA,,,\nA,,,\n", "line 3: a second task 'A'"),
])
def test_a_csv_schedule_that_cannot_be_read_is_one_error_naming_the_file_and_line(demo_ifc, tmp_path, text, message):
    path = tmp_path / "design.ifc"
    shutil.copy(demo_ifc, path)
    (tmp_path / "design.schedule.csv").write_text(text, encoding="utf-8")
    with pytest.raises(BimnavError, match=message):
        load_building(path, cache=False)
