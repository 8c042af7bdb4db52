"""Broken, unsupported or incomplete IFC input: one clear line, exit status 2, or a warning."""

from __future__ import annotations

import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.project
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.unit
import pytest

from bimnav.errors import IfcFileError, UnsupportedSchemaError
from bimnav.ifc import load_building
from conftest import bimnav_process, shared_ifc


def _inspect(path):
    return bimnav_process("inspect", path, "--json", timeout=120)


def _broken_files(tmp_path):
    original = shared_ifc("duplex.ifc").read_bytes()
    half = original.index(b"\n", len(original) // 2) + 1  # corrupt whole lines in the middle
    files = {
        "missing": (tmp_path / "nope.ifc", "no such file"),
        "directory": (tmp_path, "not a file"),
        "empty": (tmp_path / "empty.ifc", "empty"),
        "text": (tmp_path / "notes.ifc", "not an IFC file"),
        "zip": (tmp_path / "model.ifc", "ZIP"),
        "truncated": (tmp_path / "truncated.ifc", "truncated"),
        "corrupted": (tmp_path / "corrupted.ifc", "corrupted"),
        "old schema": (tmp_path / "old.ifc", "IFC2X_FINAL is not supported"),
    }
    files["empty"][0].write_bytes(b"")
    files["text"][0].write_text("Meeting notes, not a model\n")
    files["zip"][0].write_bytes(b"PK\x03\x04" + b"\x00" * 100)
    files["truncated"][0].write_bytes(original[:half])
    garbage = b"#99999=IFCWALL('x',$,#@@@@,(((;\n" + b"\x00\xff" * 50
    files["corrupted"][0].write_bytes(original[:half] + garbage + original[half:])
    files["old schema"][0].write_bytes(original.replace(b"FILE_SCHEMA(('IFC2X3'))", b"FILE_SCHEMA(('IFC2X_FINAL'))"))
    return files


def test_each_broken_file_gets_one_clear_line_and_exit_status_2(tmp_path, capsys):
    """Each file through the command line's ``main`` (what ``bimnav`` runs), and one as a process of its
    own: its exit status and its stderr as a shell sees them."""
    from bimnav.cli import main

    files = _broken_files(tmp_path)
    for kind, (path, expected) in files.items():
        status = main(["inspect", str(path), "--json"])
        out = capsys.readouterr()
        assert status == 2, kind
        lines = out.err.strip().splitlines()
        assert len(lines) == 1, (kind, out.err)
        assert expected in lines[0] and str(path.name) in lines[0], (kind, lines[0])
        assert "Traceback" not in out.err and out.out == ""
    path, expected = files["corrupted"]
    process = _inspect(path)
    (line,) = process.stderr.strip().splitlines()
    assert process.returncode == 2 and process.stdout == "" and expected in line and path.name in line


def test_the_library_raises_named_errors(tmp_path):
    files = _broken_files(tmp_path)
    with pytest.raises(UnsupportedSchemaError):
        load_building(files["old schema"][0])
    with pytest.raises(IfcFileError, match="truncated"):
        load_building(files["truncated"][0])


def _incomplete_model(path):
    """A model with a storey, a space with no geometry and a door in no wall."""
    f = ifcopenshell.api.project.create_file(version="IFC4")
    project = ifcopenshell.api.root.create_entity(f, ifc_class="IfcProject", name="incomplete")
    ifcopenshell.api.unit.assign_unit(f, units=[ifcopenshell.api.unit.add_si_unit(f, unit_type="LENGTHUNIT")])
    ifcopenshell.api.context.add_context(f, context_type="Model")
    storey = ifcopenshell.api.root.create_entity(f, ifc_class="IfcBuildingStorey", name="L0")
    ifcopenshell.api.aggregate.assign_object(f, products=[storey], relating_object=project)
    space = ifcopenshell.api.root.create_entity(f, ifc_class="IfcSpace", name="Ghost room")
    ifcopenshell.api.aggregate.assign_object(f, products=[space], relating_object=storey)
    door = ifcopenshell.api.root.create_entity(f, ifc_class="IfcDoor", name="Lonely door")
    ifcopenshell.api.spatial.assign_container(f, products=[door], relating_structure=storey)
    f.write(str(path))
    return path


def test_what_a_model_lacks_is_a_warning_naming_the_elements(tmp_path):
    building = load_building(_incomplete_model(tmp_path / "incomplete.ifc"))
    text = "\n".join(building.warnings)
    assert "spaces without geometry" in text and "Ghost room" in text
    assert "no host wall" in text and "Lonely door" in text
    assert len(building.doors) == 1 and building.spaces == ()
    out = _inspect(tmp_path / "incomplete.ifc")
    assert out.returncode == 0 and "Ghost room" in out.stdout


def test_assets_are_never_written_over_the_model_itself(demo_ifc):
    from bimnav.building import Asset
    from bimnav.errors import BimnavError
    from bimnav.ifc.assets import write_assets

    with pytest.raises(BimnavError, match="into a copy"):
        write_assets(demo_ifc, demo_ifc, [Asset("A9", "x", None, None, (1.0, 1.0, 1.0))])
