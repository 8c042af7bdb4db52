"""The semantic map exports, checked the way their readers read them."""

from __future__ import annotations

import json
import math

import pytest

from bimnav.app.exports.exports import route_graph_geojson, semantic_map_json
from bimnav.navigation import Site
from bimnav.semantic import RoomPlanner, build_semantic_map
from small_buildings import two_floors


@pytest.fixture
def planner(demo_building):
    return RoomPlanner(build_semantic_map(demo_building))


def _nav2_graph(document):
    """Read a route graph as Nav2's GeoJsonGraphFileLoader does: Points are nodes; (Multi)LineStrings
    are edges whose startid/endid must name nodes; ids are unique unsigned integers."""
    nodes, edges = {}, []
    for feature in document["features"]:
        kind = feature["geometry"]["type"]
        props = feature["properties"]
        assert isinstance(props["id"], int) and props["id"] >= 0
        if kind == "Point":
            nodes[props["id"]] = feature
        elif kind in ("MultiLineString", "LineString"):
            edges.append(props)
    ids = [f["properties"]["id"] for f in document["features"]]
    assert len(ids) == len(set(ids))
    for edge in edges:
        assert edge["startid"] in nodes and edge["endid"] in nodes
        assert edge["cost"] >= 0
    return nodes, edges


def _has_null(value):
    if value is None:
        return True
    if isinstance(value, dict):
        return any(_has_null(v) for v in value.values())
    if isinstance(value, list):
        return any(_has_null(v) for v in value)
    return False


def test_route_graph_is_a_nav2_graph_whose_halves_add_up_to_each_passage(planner):
    document = json.loads(json.dumps(route_graph_geojson(planner)))
    nodes, edges = _nav2_graph(document)
    assert not _has_null(document)  # Nav2's metadata parser takes primitives, arrays and objects only
    rooms = [n for n in nodes.values() if n["properties"]["metadata"]["kind"] == "room"]
    assert len(rooms) == 12
    by_key = {(e["startid"], e["endid"]): e for e in edges}
    ids = {n["properties"]["metadata"]["global_id"]: i for i, n in nodes.items()}
    for edge_id, passage in planner.map.passages.items():  # demo doors join two rooms: halves are unshared
        first = by_key[(ids[passage.tail], ids[passage.door])]
        second = by_key[(ids[passage.door], ids[passage.head])]
        assert first["cost"] + second["cost"] == pytest.approx(planner.passage_weight(edge_id), abs=1e-3)


def test_closed_doors_and_hazards_leave_the_route_graph(planner, demo_building):
    planner.set_door_closed(demo_building.door("D02").id)
    planner.set_hazard(demo_building.space("CORRIDOR NORD").id)
    nodes, edges = _nav2_graph(route_graph_geojson(planner))
    names = {i: n["properties"]["metadata"].get("name") for i, n in nodes.items()}
    labels = {i: n["properties"]["metadata"].get("long_name") for i, n in nodes.items()}
    assert not any(names[e["startid"]] == "D02" or names[e["endid"]] == "D02" for e in edges)
    assert not any(labels[e["endid"]] == "CORRIDOR NORD" for e in edges)


def test_semantic_map_json_lists_rooms_passages_and_impassable_doors(planner, demo_building):
    planner.set_door_closed(demo_building.door("D05").id)
    document = json.loads(json.dumps(semantic_map_json(planner)))
    assert len(document["rooms"]) == 12
    assert len(document["passages"]) == len(planner.map.passages)
    closed = [p for p in document["passages"] if p["closed"]]
    assert closed and all(p["weight"] is None for p in closed)
    assert [d["name"] for d in document["impassable_doors"]] == ["D12"]
    assert document["vertical_connections"][0]["kind"] == "stair"
    assert all(math.isfinite(p["travel_m"]) for p in document["passages"])


def test_the_exports_list_connector_passages_and_keep_them_off_the_one_map_route_graph():
    site = Site(two_floors())
    document = semantic_map_json(site.planner)
    kinds = {p["connector"] for p in document["passages"]}
    assert kinds == {None, "lift", "handover"}  # the Jackal rides the lift; the stair is carried
    stair = next(v for v in document["vertical_connections"] if v["id"] == "ST")
    assert [x["space"] for x in stair["landings"]] == ["S0", "S1"] and "climbs lifts and ramps" in stair["robot_cannot"]
    edges = [f for f in route_graph_geojson(site.planner)["features"] if f["geometry"]["type"] == "MultiLineString"]
    assert edges and all("door" in f["properties"]["metadata"] and f["properties"]["metadata"]["door"] in ("D0", "D1")
                         for f in edges)
