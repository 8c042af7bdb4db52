"""Opening IFC files (bimnav.ifc.source): each way a file can be unreadable gets one clear line naming
it (IfcFileError, exit status 2), never a traceback.

Broken files by kind (missing, a folder, empty, text, ZIP, truncated, corrupted, an old schema), then
mutated real files: whatever is done to a file, bimnav reads a Building or says in one line what is
wrong with it. The mutations are Hypothesis's: cuts (with and without the trailer put back), byte
flips, deleted entities, references to entities that are not there, absurd length units, spaces of no
area or crossing themselves, doors taken out of their walls.
"""

from __future__ import annotations

import re

import ifcopenshell
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bimnav.errors import BimnavError, IfcFileError, UnsupportedSchemaError
from bimnav.ifc import load_building, open_ifc
from conftest import bimnav_process, shared_ifc

SOURCES = ("3rooms_Heater_AirTerminal_Table_with_SB.ifc", "ExampleHOM.ifc")
TRAILER = b"ENDSEC;\nEND-ISO-10303-21;\n"
FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture],
                derandomize=True)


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
    for kind, (path, expected) in files.items():
        with pytest.raises(IfcFileError) as caught:
            open_ifc(path)
        assert expected in str(caught.value) and str(caught.value).startswith(f"{path}: "), kind


def test_a_sound_file_opens_as_ifcopenshell_opens_it():
    path = shared_ifc("ExampleHOM.ifc")
    opened, plain = open_ifc(path), ifcopenshell.open(str(path))
    assert opened.schema == plain.schema == "IFC4"
    assert [e.GlobalId for e in opened.by_type("IfcRoot")] == [e.GlobalId for e in plain.by_type("IfcRoot")]


def _lines(name: str) -> list[bytes]:
    return shared_ifc(name).read_bytes().splitlines(keepends=True)


def _entity_lines(lines: list[bytes]) -> list[int]:
    return [i for i, line in enumerate(lines) if line.startswith(b"#")]


@st.composite
def mutated(draw) -> tuple[str, bytes]:
    name = draw(st.sampled_from(SOURCES))
    lines = _lines(name)
    entities = _entity_lines(lines)
    kind = draw(st.sampled_from(["cut", "cut+trailer", "flip", "delete", "dangling", "units", "flat space",
                                 "bow-tie space", "door out of wall"]))
    if kind in ("cut", "cut+trailer"):
        at = draw(st.integers(1, len(lines) - 1))
        body = b"".join(lines[:at]) + (TRAILER if kind == "cut+trailer" else b"")
    elif kind == "flip":
        data = bytearray(b"".join(lines))
        for _ in range(draw(st.integers(1, 20))):
            data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
        body = bytes(data)
    elif kind == "delete":
        gone = set(draw(st.lists(st.sampled_from(entities), min_size=1, max_size=30)))
        body = b"".join(line for i, line in enumerate(lines) if i not in gone)
    elif kind == "dangling":
        i = draw(st.sampled_from(entities))
        body = b"".join(lines[:i] + [re.sub(rb"#(\d+)(?=[,)])", b"#987654321", lines[i], count=1)] + lines[i + 1:])
    elif kind == "units":
        prefix = draw(st.sampled_from([b".EXA.", b".ATTO.", b".KILO.", b"$"]))
        body = re.sub(rb"IFCSIUNIT\(\*,\.LENGTHUNIT\.,[^,]*,", b"IFCSIUNIT(*,.LENGTHUNIT.," + prefix + b",",
                      b"".join(lines))
    elif kind == "flat space":  # every point of the model's 2D polylines on one line: zero area
        body = re.sub(rb"IFCCARTESIANPOINT\(\(([-\d.E]+),([-\d.E]+)\)\)", rb"IFCCARTESIANPOINT((\1,0.))",
                      b"".join(lines))
    elif kind == "bow-tie space":  # polylines' points swapped pairwise: outlines that cross themselves
        text = b"".join(lines)
        body = re.sub(rb"IFCPOLYLINE\(\((#\d+),(#\d+),(#\d+),(#\d+)", rb"IFCPOLYLINE((\1,\3,\2,\4", text)
    else:  # doors out of their walls: every fills-voids relation dropped
        body = b"".join(line for line in lines if b"IFCRELFILLSELEMENT" not in line)
    return kind, body


@pytest.mark.slow
@FUZZ
@given(case=mutated())
def test_a_mutated_model_is_read_or_refused_in_one_line(case, tmp_path_factory):
    kind, body = case
    path = tmp_path_factory.mktemp("fuzz") / "mutated.ifc"
    path.write_bytes(body)
    try:
        building = load_building(path, progress=False)
    except BimnavError as exc:
        message = str(exc)
        assert "\n" not in message and str(path) in message, (kind, message)
        return
    assert building.storeys is not None  # read: a Building, whatever it holds
    for space in building.spaces:
        assert space.footprint.is_valid and space.area_m2 >= 0.0, (kind, space.id)


def test_a_file_cut_and_closed_again_is_refused_as_cut(tmp_path):
    """Cut in the middle and given its trailer back, FZK-Haus used to load as a smaller building, exit 0."""
    data = shared_ifc("AC20-FZK-Haus.ifc").read_bytes()
    cut = data[: data.index(b"\n", len(data) // 3) + 1] + TRAILER
    path = tmp_path / "cut.ifc"
    path.write_bytes(cut)
    out = bimnav_process("inspect", path, timeout=120)
    assert out.returncode == 2 and out.stdout == ""
    assert "cut short or corrupted" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_file_with_no_entities_is_refused_as_empty(tmp_path):
    path = tmp_path / "hollow.ifc"
    path.write_bytes(b"ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('IFC4'));\nENDSEC;\nDATA;\n" + TRAILER)
    with pytest.raises(BimnavError, match="holds no entities"):
        load_building(path)


def test_a_name_that_holds_a_hash_is_no_reference(tmp_path):
    """'#98765' inside a string is text, not a reference: the model still opens."""
    data = shared_ifc("3rooms_Heater_AirTerminal_Table_with_SB.ifc").read_bytes()
    renamed, count = re.subn(rb"(IFCSPACE\('[^']*',(?:#\d+|\$),)'[^']*'", rb"\1'Room #98765'", data, count=1)
    assert count == 1
    path = tmp_path / "hash.ifc"
    path.write_bytes(renamed)
    assert "Room #98765" in {s.name for s in load_building(path).spaces}


def test_a_reference_written_with_leading_zeros_is_to_the_entity_it_numbers(tmp_path):
    """``#012`` is entity 12: the references are compared as written first, then as numbers."""
    data = shared_ifc("3rooms_Heater_AirTerminal_Table_with_SB.ifc").read_bytes()
    body = data.index(b"DATA;")
    padded, count = re.subn(rb"#(\d+)([,)])", rb"#0\1\2", data[body:], count=1)
    assert count == 1
    path = tmp_path / "padded.ifc"
    path.write_bytes(data[:body] + padded)
    assert open_ifc(path).schema == "IFC4"
