"""What the page's 3-D view reads from a real server on the demo building: the building's glTF (the file
``bimnav export-3d`` writes), a picked element's properties (checked against the model by IfcOpenShell,
walked by hand), and the latest scan (its points on the storey's walls)."""

from __future__ import annotations

import math
from dataclasses import replace

import httpx
import ifcopenshell
import pygltflib
import pytest
from shapely.geometry import Point
from shapely.ops import unary_union

from bimnav.app.server.guard import Policy
from conftest import HTTP_TIMEOUT_S, bimnav_cli, running_server


@pytest.fixture(scope="module")
def served(demo_building):
    with running_server(demo_building) as running:
        yield running


@pytest.fixture(scope="module")
def model(demo_ifc):
    return ifcopenshell.open(str(demo_ifc))


def _get(served, path, **kwargs):
    return httpx.get(f"{served[0]}{path}", timeout=HTTP_TIMEOUT_S, **kwargs)


def test_the_building_glb_is_the_file_export_3d_writes_and_is_made_once(served, demo_ifc, tmp_path):
    answer = _get(served, "/api/building.glb")
    assert answer.status_code == 200 and answer.headers["content-type"] == "model/gltf-binary"
    assert bimnav_cli("export-3d", demo_ifc, "-o", tmp_path / "cli.glb").returncode == 0
    (tmp_path / "served.glb").write_bytes(answer.content)
    served_doc = pygltflib.GLTF2().load_binary(str(tmp_path / "served.glb"))
    cli_doc = pygltflib.GLTF2().load_binary(str(tmp_path / "cli.glb"))
    assert [(n.name, n.extras, n.translation) for n in served_doc.nodes] == \
        [(n.name, n.extras, n.translation) for n in cli_doc.nodes]
    assert served_doc.binary_blob() == cli_doc.binary_blob()
    assert _get(served, "/api/building.glb").content == answer.content  # kept: the same bytes


def test_an_element_s_properties_are_the_model_s(served, model):
    door = next(d for d in model.by_type("IfcDoor") if _own_psets(d))  # the demo's one-way doors
    answer = _get(served, f"/api/model/elements/{door.GlobalId}")
    assert answer.status_code == 200, answer.text
    shown = answer.json()
    assert (shown["global_id"], shown["ifc_class"], shown["name"]) == (door.GlobalId, door.is_a(), door.Name or "")
    storey = door.ContainedInStructure[0].RelatingStructure
    assert (shown["storey"], shown["storey_name"]) == (storey.GlobalId, storey.Name)
    for name, values in _own_psets(door).items():
        assert {k: shown["property_sets"][name][k] for k in values} == values
    wall = model.by_type("IfcWall")[0]
    assert _get(served, f"/api/model/elements/{wall.GlobalId}").json()["ifc_class"] == wall.is_a()


def _own_psets(element) -> dict[str, dict]:
    """The element's own property sets, walked by hand through IfcRelDefinesByProperties."""
    found = {}
    for rel in element.IsDefinedBy:
        definition = rel.RelatingPropertyDefinition if rel.is_a("IfcRelDefinesByProperties") else None
        if definition is not None and definition.is_a("IfcPropertySet"):
            found[definition.Name] = {p.Name: p.NominalValue.wrappedValue for p in definition.HasProperties}
    return found


@pytest.mark.parametrize("global_id, why", [("2O2Fr$t4X7Zf8NOew3FLOH", "no element has it"),
                                            ("not a GlobalId at all", "no element has it"),
                                            ("space", "an IfcSpace, not an element")])
def test_an_unknown_global_id_is_a_404_that_names_it(served, model, global_id, why):
    if global_id == "space":
        global_id = model.by_type("IfcSpace")[0].GlobalId
    answer = _get(served, f"/api/model/elements/{global_id}")
    assert answer.status_code == 404
    assert answer.json()["detail"] == f"GlobalId {global_id!r} in demo.ifc: {why}"


def test_the_scan_s_points_lie_on_the_storey_s_walls(served, demo_building):
    _, _, session = served
    deadline = _until_scan(served)
    assert deadline, "no scan came"
    scan = _get(served, "/api/scan").json()
    assert scan["storey"] == session.storey and scan["height_m"] == session.site.robot.lidar_height_m
    solid = unary_union([w.footprint for w in demo_building.walls if w.storey == scan["storey"]]
                        + [c.footprint for c in demo_building.columns if c.storey == scan["storey"]])
    robot = _get(served, "/api/state").json()["robot"]
    near = [solid.distance(Point(x, y)) < 0.1 for x, y in scan["points"]]
    assert len(near) > 100 and sum(near) >= 0.95 * len(near)
    assert all(math.dist((x, y), (robot["x"], robot["y"])) <= 30.0 for x, y in scan["points"])


def _until_scan(served) -> bool:
    import time

    deadline = time.monotonic() + 15
    while time.monotonic() < deadline:
        if _get(served, "/api/scan").json()["points"]:
            return True
        time.sleep(0.05)
    return False


def test_off_loopback_the_3d_view_needs_the_token(demo_building):
    with running_server(demo_building, policy=Policy("test-token", view_needs_token=True)) as (base, token, _):
        for path in ("/api/building.glb", "/api/scan", "/api/model/elements/x"):
            assert httpx.get(f"{base}{path}", timeout=HTTP_TIMEOUT_S).status_code == 401, path
        assert httpx.get(f"{base}/api/scan", headers={"X-Bimnav-Token": token}, timeout=HTTP_TIMEOUT_S).status_code == 200


def test_without_its_model_file_the_3d_view_says_so(demo_building, tmp_path):
    gone = replace(demo_building, source=str(tmp_path / "moved.ifc"))
    with running_server(gone) as (base, _, _):
        for path in ("/api/building.glb", "/api/model/elements/x"):
            answer = httpx.get(f"{base}{path}", timeout=HTTP_TIMEOUT_S)
            assert answer.status_code == 404
            assert "moved.ifc" in answer.json()["detail"] and "cannot be read" in answer.json()["detail"]
