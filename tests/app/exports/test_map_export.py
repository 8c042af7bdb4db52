"""`bimnav map`: Nav2 files read back the way map_server reads them, and the other exports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bimnav.grid import build_occupancy_grid
from conftest import bimnav_cli


def read_map_yaml(path: Path) -> dict:
    """The flat YAML of a Nav2 map: ``key: value`` lines, origin as a [x, y, yaw] list."""
    fields = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(":")
        value = value.strip()
        if value.startswith("["):
            fields[key.strip()] = [float(v) for v in value.strip("[]").split(",")]
        else:
            try:
                fields[key.strip()] = float(value)
            except ValueError:
                fields[key.strip()] = value
    return fields


def read_pgm(path: Path) -> np.ndarray:
    """A binary P5 PGM (comments allowed in the header)."""
    data = path.read_bytes()
    tokens, position = [], 0
    while len(tokens) < 4:
        while data[position:position + 1].isspace():
            position += 1
        if data[position:position + 1] == b"#":
            position = data.index(b"\n", position) + 1
            continue
        end = position
        while not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[position:end].decode())
        position = end
    assert tokens[0] == "P5"
    width, height, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert maxval == 255
    pixels = np.frombuffer(data[position + 1: position + 1 + width * height], np.uint8)
    return pixels.reshape(height, width)


def load_like_map_server(yaml_path: Path):
    """map_server's trinary reading: p = (255 - x) / 255 (negate 0, or x / 255 with negate 1);
    p > occupied_thresh → occupied, p < free_thresh → free, else unknown. The image's first row
    is the top of the map; origin is the lower-left pixel's pose."""
    meta = read_map_yaml(yaml_path)
    assert meta["mode"] == "trinary"
    pixels = read_pgm(yaml_path.parent / meta["image"]).astype(float)
    p = pixels / 255.0 if meta["negate"] else (255.0 - pixels) / 255.0
    occupied = p > meta["occupied_thresh"]
    free = p < meta["free_thresh"]
    unknown = ~occupied & ~free
    return meta, np.flipud(occupied), np.flipud(free), np.flipud(unknown)


@pytest.fixture(scope="module")
def exported(tmp_path_factory, demo_ifc):
    out = tmp_path_factory.mktemp("maps")
    result = bimnav_cli("map", demo_ifc, "-o", out, "--hazard", "HALL CENTRAL", "--json")
    assert result.returncode == 0, result.stderr
    return out, json.loads(result.stdout)


def test_every_file_is_written(exported):
    out, report = exported
    names = {Path(p).name for p in report["files"]}
    assert names == {"map.yaml", "keepout_mask.yaml", "glass_mask.yaml", "semantic_map.json",
                     "route_graph.geojson", "preview.png", "building_semantic_map.json", "building_route_graph.geojson"}
    for stem in ("map", "keepout_mask", "glass_mask"):
        assert (out / f"{stem}.pgm").exists()
    assert (out / "preview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_map_round_trips_through_a_map_server_reader(exported, demo_building):
    out, _ = exported
    meta, occupied, free, unknown = load_like_map_server(out / "map.yaml")
    # the map is the robot's: a door it does not fit through (the demo's 0.60 m D12) is closed on it
    from bimnav.semantic import build_semantic_map

    grid = build_occupancy_grid(demo_building, closed_doors=build_semantic_map(demo_building).impassable)
    assert build_semantic_map(demo_building).impassable
    assert meta["resolution"] == pytest.approx(grid.frame.resolution_m)
    assert meta["origin"][:2] == pytest.approx([grid.frame.origin_x_m, grid.frame.origin_y_m])
    assert np.array_equal(occupied, grid.occupied)
    assert np.array_equal(unknown, grid.unknown & ~grid.occupied)
    assert np.array_equal(free, ~grid.occupied & ~grid.unknown)
    # and a world point maps to the same place: the west exterior wall at x = 0 is occupied
    col = int((0.0 - meta["origin"][0]) / meta["resolution"])
    row = int((12.0 - meta["origin"][1]) / meta["resolution"])
    assert occupied[row, col] and free[row, col + 20]


def test_the_keepout_mask_covers_the_hazard_and_the_glass_mask_the_curtain_wall(exported, demo_building):
    out, _ = exported
    meta, keepout, _, _ = load_like_map_server(out / "keepout_mask.yaml")
    hall = demo_building.space("HALL CENTRAL")
    x, y = hall.interior_point
    res, (ox, oy, _) = meta["resolution"], meta["origin"]
    assert keepout[int((y - oy) / res), int((x - ox) / res)]
    assert keepout.sum() * res * res == pytest.approx(hall.area_m2, rel=0.05)
    _, glass, _, _ = load_like_map_server(out / "glass_mask.yaml")
    assert glass[int((1.0 - oy) / res), int((15.0 - ox) / res)]  # CORRIDOR SUD, by the curtain wall
    assert not glass[int((17.0 - oy) / res), int((8.0 - ox) / res)]  # BUREAU 201




def test_map_all_storeys_writes_each_storey_of_the_upper_floor_demo_in_a_folder_of_its_own(tmp_path):
    from bimnav.app.exports.map_export import export_maps
    from bimnav.ifc import load_building
    from bimnav.ifc.demo import write_demo_building

    building = load_building(write_demo_building(tmp_path / "upper.ifc", upper_floor=True))
    written = export_maps(building, tmp_path / "maps", all_storeys=True)
    assert sorted({p.parent.name for p in written}) == ["R+1", "RDC", "maps"]  # the storeys, the building
    for storey in building.storeys:
        meta, occupied, _, _ = load_like_map_server(tmp_path / "maps" / storey.name / "map.yaml")
        walls = [w.footprint for w in building.walls if w.storey == storey.id]
        x0 = min(w.bounds[0] for w in walls)  # the storey's own walls, read from the model: R+1 starts at x = 30
        assert x0 - 1.5 <= meta["origin"][0] <= x0
        col = int((x0 + 0.05 - meta["origin"][0]) / meta["resolution"])
        assert occupied[:, col].any()  # its westmost wall is on its own map


@pytest.mark.slow  # Office_A's three storeys exported
def test_each_storeys_export_holds_that_storey_only_and_the_building_s_holds_them_all(load_real, tmp_path):
    from bimnav.app.exports.map_export import export_maps

    building = load_real("Office_A_20110811.ifc")
    export_maps(building, tmp_path, all_storeys=True)
    whole = json.loads((tmp_path / "building_route_graph.geojson").read_text())
    whole_rooms = {f["properties"]["metadata"]["global_id"] for f in whole["features"]
                   if f["geometry"]["type"] == "Point" and f["properties"]["metadata"]["kind"] == "room"}
    assert whole_rooms == {s.id for s in building.spaces if s.storey is not None}
    per_storey: dict[str, set[str]] = {}
    connectors = 0
    for folder in sorted(p for p in tmp_path.iterdir() if p.is_dir()):
        graph = json.loads((folder / "route_graph.geojson").read_text())
        semantic = json.loads((folder / "semantic_map.json").read_text())
        storey = semantic["storey"]
        nodes = {f["properties"]["id"]: f["properties"]["metadata"] for f in graph["features"]
                 if f["geometry"]["type"] == "Point"}
        rooms = {m["global_id"] for m in nodes.values() if m["kind"] == "room"}
        assert {building.space(r).storey for r in rooms} <= {storey}, folder.name  # the roof has walls, no rooms
        assert {r["id"] for r in semantic["rooms"]} == rooms
        for edge in (f["properties"] for f in graph["features"] if f["geometry"]["type"] == "MultiLineString"):
            assert edge["startid"] in nodes and edge["endid"] in nodes  # no edge to another storey's node
        connectors += sum(len(m.get("connectors", ())) for m in nodes.values())
        per_storey[storey] = rooms
    assert set().union(*per_storey.values()) == whole_rooms  # the storeys add up to the building
    assert sum(map(len, per_storey.values())) == len(whole_rooms)
    assert connectors > 0  # Office_A's stairs leave Level 1 and Level 2: marked on the rooms they leave from
