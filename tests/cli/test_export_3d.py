"""``bimnav export-3d``: its options, output and refusals (the file it writes: tests/app/exports/test_gltf.py)."""

from __future__ import annotations

import json

import pygltflib

from conftest import bimnav_cli


def test_one_storey_to_glb(demo_ifc, demo_building, tmp_path):
    storey = demo_building.storeys[0]
    out = bimnav_cli("export-3d", demo_ifc, "-o", tmp_path / "ground.glb", "--storey", storey.name, "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    doc = pygltflib.GLTF2().load_binary(str(tmp_path / "ground.glb"))
    roots = doc.scenes[doc.scene].nodes
    assert [doc.nodes[i].name for i in roots] == [storey.name] and summary["storeys"] == 1
    assert len(doc.nodes[roots[0]].children) == summary["elements"] == len(doc.meshes)


def test_refusals_in_one_line(demo_ifc, tmp_path):
    (tmp_path / "folder.glb").mkdir()
    for args, message in (([tmp_path / "b.gltf"], "must end in .glb"), ([tmp_path / "folder.glb"], "a folder"),
                          ([tmp_path / "b.glb", "--storey", "Attic"], "no storey called 'Attic'")):
        out = bimnav_cli("export-3d", demo_ifc, "-o", *args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1
    missing = bimnav_cli("export-3d", tmp_path / "none.ifc", "-o", tmp_path / "b.glb")
    assert missing.returncode == 2 and "no such file" in missing.stderr
    assert not (tmp_path / "b.glb").exists()
