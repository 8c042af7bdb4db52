"""``export-3d``'s glTF: read back with pygltflib, checked against IfcOpenShell's own geometry and the
Khronos glTF validator."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom
import numpy as np
import pygltflib
import pytest

from bimnav.app.exports.gltf import write_gltf
from bimnav.ifc.bodies import read_bodies
from conftest import IFC_DIR, ROOT, bimnav_cli, shared_ifc

VALIDATOR = ROOT / "scripts" / "validate_gltf.mjs"
THREE_ROOMS = "3rooms_Heater_AirTerminal_Table_with_SB.ifc"


def validate(*paths: Path) -> list[dict]:
    """The Khronos validator's report of each file (node and the locked npm package must be installed:
    ``bash scripts/setup.sh test``)."""
    node = shutil.which("node")
    assert node and (ROOT / "node_modules" / "gltf-validator").is_dir(), "run bash scripts/setup.sh test (node, npm ci)"
    done = subprocess.run([node, str(VALIDATOR), *map(str, paths)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert done.returncode in (0, 1), done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def read_back(path: Path) -> tuple[pygltflib.GLTF2, dict[str, np.ndarray]]:
    """The file and, by node name, each element's vertices in glTF's frame (node translation applied)."""
    doc = pygltflib.GLTF2().load_binary(str(path))
    blob = doc.binary_blob()
    points = {}
    for node in doc.nodes:
        if node.mesh is None:
            continue
        accessor = doc.accessors[doc.meshes[node.mesh].primitives[0].attributes.POSITION]
        view = doc.bufferViews[accessor.bufferView]
        start = view.byteOffset + (accessor.byteOffset or 0)
        local = np.frombuffer(blob, dtype=np.float32, count=accessor.count * 3, offset=start).reshape(-1, 3)
        points[node.name] = local.astype(float) + np.asarray(node.translation)
    return doc, points


@pytest.fixture(scope="module")
def demo_glb(demo_ifc, tmp_path_factory):
    path = tmp_path_factory.mktemp("gltf") / "demo.glb"
    write_gltf(read_bodies(demo_ifc), path)
    return path


def test_walls_in_gltf_axes(demo_glb, demo_building):
    """The import's walls (their extrusion profiles, no kernel) turned to +Y up: map (x, y, z) -> (x, z, -y)."""
    _, points = read_back(demo_glb)
    for wall in demo_building.walls:
        x0, y0, x1, y1 = wall.footprint.bounds
        found = points[wall.id]
        np.testing.assert_allclose(found.min(axis=0), [x0, wall.z_min_m, -y1], atol=1e-3)
        np.testing.assert_allclose(found.max(axis=0), [x1, wall.z_max_m, -y0], atol=1e-3)


def test_nodes_extras_storeys_and_glass(demo_glb, demo_building):
    doc, _ = read_back(demo_glb)
    roots = [doc.nodes[i] for i in doc.scenes[doc.scene].nodes]
    storeys = [s for s in demo_building.storeys]
    assert [n.name for n in roots] == [s.name for s in storeys]
    assert [n.extras["global_id"] for n in roots] == [s.id for s in storeys]
    walls = {w.id: w for w in demo_building.walls}
    seen = set()
    for root, storey in zip(roots, storeys):
        for child in (doc.nodes[i] for i in root.children):
            seen.add(child.name)
            assert child.extras["global_id"] == child.name and child.extras["storey"] == storey.id
            material = doc.materials[doc.meshes[child.mesh].primitives[0].material]
            assert material.extras["ifc_class"] == child.extras["ifc_class"]
            wall = walls.get(child.name)
            if wall is not None:
                assert child.extras["name"] == wall.name and list(wall.materials) == child.extras["materials"]
                alpha = material.pbrMetallicRoughness.baseColorFactor[3]
                assert (material.alphaMode, alpha < 1.0) == (("BLEND", True) if wall.is_glass else ("OPAQUE", False))
    assert set(walls) <= seen and {d.id for d in demo_building.doors} <= seen


def test_against_ifcopenshell_in_world_coordinates(tmp_path):
    """Oracle: IfcOpenShell's iterator placing the shapes itself (world coordinates), element by element."""
    path = shared_ifc(THREE_ROOMS)
    write_gltf(read_bodies(path), tmp_path / "three.glb")
    _, points = read_back(tmp_path / "three.glb")
    ifc_file = ifcopenshell.open(str(path))
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", True)
    products = [e for e in ifc_file.by_type("IfcElement")
                if not e.is_a("IfcFeatureElement") and not e.is_a("IfcVirtualElement") and e.Representation]
    iterator = ifcopenshell.geom.iterator(settings, ifc_file, 1, include=products)
    expected = {}
    assert iterator.initialize()
    while True:
        shape = iterator.get()
        verts = np.asarray(shape.geometry.verts, dtype=float).reshape(-1, 3)
        if len(shape.geometry.faces):
            expected[shape.guid] = verts
        if not iterator.next():
            break
    assert len(expected) > 20 and set(points) == set(expected)
    for guid, verts in expected.items():
        x, y, z = verts.T
        turned = np.column_stack([x, z, -y])
        np.testing.assert_allclose(points[guid].min(axis=0), turned.min(axis=0), atol=1e-4)
        np.testing.assert_allclose(points[guid].max(axis=0), turned.max(axis=0), atol=1e-4)
    # each node's role by its class, as IFC's class tree has it: the furniture (IfcFurnishingElement's
    # IfcFurniture), the services (IfcDistributionElement's IfcAirTerminal, IfcSpaceHeater) and the proxy
    # are contents, the walls, windows, slabs and doors structure
    doc, _ = read_back(tmp_path / "three.glb")
    roles = {n.extras["ifc_class"]: n.extras["role"] for n in doc.nodes if n.mesh is not None}
    assert roles == {"IfcFurniture": "contents", "IfcAirTerminal": "contents", "IfcSpaceHeater": "contents",
                     "IfcBuildingElementProxy": "contents", "IfcWall": "structure", "IfcWindow": "structure",
                     "IfcSlab": "structure", "IfcDoor": "structure"}


def test_validator_finds_a_broken_file(demo_glb, tmp_path):
    """The validator is awake: a file whose position bounds lie is an error."""
    doc = pygltflib.GLTF2().load_binary(str(demo_glb))
    doc.accessors[0].max = [v + 1.0 for v in doc.accessors[0].max]
    broken = tmp_path / "broken.glb"
    doc.save_binary(str(broken))
    good, bad = validate(demo_glb, broken)
    assert good["errors"] == 0 and good["warnings"] == 0, good["messages"]
    assert bad["errors"] >= 1 and any(m["code"] == "ACCESSOR_MAX_MISMATCH" for m in bad["messages"])


def _with_walls() -> list[str]:
    """The shared models that have an IfcWall (or a subtype of it)."""
    wall = re.compile(rb"=\s*IFCWALL(STANDARDCASE|ELEMENTEDCASE)?\s*\(", re.IGNORECASE)
    return [path.name for path in sorted(IFC_DIR.glob("*.ifc")) if wall.search(path.read_bytes())]


@pytest.mark.slow
def test_every_model_with_walls_is_valid_gltf(tmp_path):
    """``bimnav export-3d`` on each shared model that has walls: the Khronos validator finds no error (and
    no warning)."""
    names = _with_walls()
    assert len(names) >= 10
    written = []
    for name in names:
        out = tmp_path / f"{Path(name).stem}.glb"
        done = bimnav_cli("export-3d", shared_ifc(name), "-o", out, "--json")
        assert done.returncode == 0, done.stderr
        assert json.loads(done.stdout)["elements"] > 0
        written.append(out)
    reports = validate(*written)
    assert [(Path(r["path"]).name, r["errors"], r["warnings"]) for r in reports] == [(p.name, 0, 0) for p in written], \
        [r["messages"] for r in reports if r["errors"] or r["warnings"]]
    assert os.path.getsize(written[0]) > 0
