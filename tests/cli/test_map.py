"""``bimnav map``: its options and refusals (the files it writes: tests/app/exports/test_map_export.py)."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import bimnav_cli


def test_map_refuses_bad_options(demo_ifc, tmp_path):
    for args, message in ((["--resolution", "0"], "is not a positive number"), (["--resolution", "nan"], "not a finite"),
                          (["--storey", "Attic"], "no storey called"),
                          (["--hazard", "Nowhere"], "no room called")):
        result = bimnav_cli("map", demo_ifc, "-o", tmp_path, *args)
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_map_refuses_a_broken_robot_profile_in_one_line(demo_ifc, tmp_path):
    (tmp_path / "bad.toml").write_text("width_m = 'wide'\n")
    out = bimnav_cli("map", demo_ifc, "-o", tmp_path / "maps", "--robot-profile", tmp_path / "bad.toml")
    assert out.returncode == 2 and "width_m must be a number" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "maps").exists()


def test_one_storey_or_all_not_both(demo_ifc, tmp_path):
    out = bimnav_cli("map", demo_ifc, "-o", tmp_path, "--storey", "R+0", "--all-storeys")
    assert out.returncode == 2 and "not allowed with argument" in out.stderr


def test_the_listed_files_are_the_files_written_and_the_resolution_is_the_one_asked(demo_ifc, tmp_path):
    out = bimnav_cli("map", demo_ifc, "-o", tmp_path / "maps", "--resolution", "0.1", "--json")
    assert out.returncode == 0, out.stderr
    listed = {Path(p) for p in json.loads(out.stdout)["files"]}
    written = {p for p in (tmp_path / "maps").iterdir() if p.suffix != ".pgm"}  # the YAML files name their images
    assert listed == written
    assert "resolution: 0.1" in (tmp_path / "maps" / "map.yaml").read_text()
    text = bimnav_cli("map", demo_ifc, "-o", tmp_path / "again", "--resolution", "0.1")
    assert {Path(p) for p in text.stdout.split()} == {tmp_path / "again" / p.name for p in listed}
