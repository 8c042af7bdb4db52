"""``bimnav inspect``: what bimnav extracted from a model, as JSON and as a table."""

from __future__ import annotations

import json

import pytest

from conftest import bimnav_cli as bimnav


def test_inspect_json_has_the_documented_fields(demo_ifc):
    out = bimnav("inspect", demo_ifc, "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert {"schema", "storeys", "spaces", "doors", "walls", "warnings"} <= set(report)
    assert set(report["storeys"][0]) >= {"id", "name", "elevation_m"}
    assert set(report["spaces"][0]) >= {"id", "name", "long_name", "storey", "area_m2", "centroid", "materials",
                                        "glazed"}
    assert set(report["doors"][0]) >= {"id", "name", "spaces", "link_source", "width_m", "operation", "one_way"}
    assert set(report["walls"]) >= {"count", "glass_count"}
    space_ids = {s["id"] for s in report["spaces"]}
    assert all(set(d["spaces"]) <= space_ids for d in report["doors"])
    assert report["walls"]["glass_count"] == 21


def test_inspect_table_is_readable(demo_ifc):
    out = bimnav("inspect", demo_ifc)
    assert out.returncode == 0
    assert "CORRIDOR OUEST <-> HALL CENTRAL" in out.stdout
    assert "Spaces (12)" in out.stdout and "Doors (15)" in out.stdout
    assert "(one-way)" in out.stdout


def test_inspect_refuses_a_missing_or_broken_file_in_one_line(tmp_path):
    missing = bimnav("inspect", tmp_path / "none.ifc")
    assert missing.returncode == 2 and missing.stderr.startswith("bimnav: error: ")
    assert len(missing.stderr.strip().splitlines()) == 1 and "Traceback" not in missing.stderr
    (tmp_path / "broken.ifc").write_text("ISO-10303-21;\nthis is not a model\n")
    broken = bimnav("inspect", tmp_path / "broken.ifc", "--json")
    assert broken.returncode == 2 and broken.stdout == "" and "Traceback" not in broken.stderr


def test_inspect_json_counts_agree_with_the_table(demo_ifc):
    report = json.loads(bimnav("inspect", demo_ifc, "--json").stdout)
    table = bimnav("inspect", demo_ifc).stdout
    assert f"Spaces ({len(report['spaces'])})" in table and f"Doors ({len(report['doors'])})" in table


@pytest.mark.slow  # Office_A read afresh
def test_inspect_from_the_cache_recomputes_nothing_and_prints_what_a_fresh_read_prints(tmp_path):
    """Office_A's building and its islands read from the cache: no IfcOpenShell, SciPy or numba imported
    (reading the file, rasterizing the storeys, labelling the grids' components need them)."""
    import os
    import subprocess
    import sys

    from conftest import ROOT, shared_ifc

    probe = ("import runpy, sys; sys.argv = ['bimnav', 'inspect', sys.argv[1]]\n"
             "try:\n    runpy.run_module('bimnav', run_name='__main__')\nexcept SystemExit:\n    pass\n"
             "print('loaded:', sorted(m for m in ('ifcopenshell', 'scipy', 'numba') if m in sys.modules))")
    env = os.environ | {"BIMNAV_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(ROOT / "src")}
    path = str(shared_ifc("Office_A_20110811.ifc"))
    runs = [subprocess.run([sys.executable, "-c", probe, path], capture_output=True, text=True, env=env, check=True)
            for _ in range(2)]
    fresh, cached = (run.stdout.rsplit("loaded: ", 1) for run in runs)
    assert fresh[1].strip() == "['ifcopenshell', 'numba', 'scipy']" and cached[1].strip() == "[]"
    assert cached[0] == fresh[0] and "Islands" in cached[0]


def test_inspect_lists_the_model_s_schedule_and_its_json_has_it(demo_ifc, tmp_path):
    import ifcopenshell
    import ifcopenshell.api.sequence as sequence

    model = ifcopenshell.open(str(demo_ifc))
    walls = sorted(model.by_type("IfcWall"), key=lambda w: w.id())[:2]
    work = sequence.add_work_schedule(model, name="Planning chantier")
    parent = sequence.add_task(model, work_schedule=work, name="Gros oeuvre", identification="A")
    child = sequence.add_task(model, parent_task=parent, name="Murs nord", identification="A.1")
    sequence.edit_task_time(model, task_time=sequence.add_task_time(model, task=child),
                            attributes={"ScheduleStart": "2026-03-02T09:00:00", "ScheduleFinish": "2026-03-06T17:00:00"})
    for wall in walls:
        sequence.assign_product(model, relating_product=wall, related_object=child)
    path = tmp_path / "scheduled.ifc"
    model.write(str(path))
    report = json.loads(bimnav("inspect", path, "--json").stdout)
    schedule = report["schedule"]
    assert schedule["name"] == "Planning chantier" and schedule["source"] == "ifc"
    assert [(t["name"], t["parent"]) for t in schedule["tasks"]] == [("Gros oeuvre", None),
                                                                     ("Murs nord", parent.GlobalId)]
    north = schedule["tasks"][1]
    assert (north["start"], north["finish"]) == ("2026-03-02T09:00:00", "2026-03-06T17:00:00")
    assert sorted(north["elements"]) == sorted(w.GlobalId for w in walls)
    table = bimnav("inspect", path).stdout
    assert "Schedule Planning chantier (2 tasks, from the model)" in table
    # the summary task spans its subtask and builds what it builds; the subtask is indented under it
    assert any(line.split() == ["Gros", "oeuvre", "2026-03-02", "2026-03-06", "2"] for line in table.splitlines())
    assert "    Murs nord" in table
    assert json.loads(bimnav("inspect", demo_ifc, "--json").stdout)["schedule"] is None
