"""Files for other tools: the semantic map as JSON, and as a Nav2 Route Server graph (GeoJSON), each of the
whole building or of one storey (its rooms, the doors between them, and the changes of storeys that leave
it, marked as such)."""

from __future__ import annotations

import math
from typing import Any

from bimnav.geometry.polygons import polygon_to_coords
from bimnav.semantic import RoomPlanner, SemanticMap
from bimnav.semantic.weights import distance_term


def _on(storey: str | None, *spaces: str | None) -> bool:
    """Whether a thing of ``spaces``' storeys belongs to the export of ``storey`` (None: every storey)."""
    return storey is None or storey in spaces


def semantic_map_json(planner: RoomPlanner, storey: str | None = None) -> dict[str, Any]:
    """The rooms, door passages and their current weights, as plain JSON: of the whole building, or of
    ``storey`` (a GlobalId): its rooms, the passages that start or end on it (a change of storeys that
    leaves it has its ``connector`` set) and the stairs, ramps and lifts it has."""
    smap = planner.map
    building = smap.building

    def storey_of(space_id: str) -> str | None:
        return smap.space(space_id).storey

    return {
        "building": building.name,
        "storey": storey,
        "source": building.source,
        "weights": planner.profile.as_dict(),
        "typical_travel_m": round(smap.typical_travel_m, 3),
        "rooms": [
            {
                "id": space.id, "name": space.name, "long_name": space.long_name, "storey": space.storey,
                "interior": [round(c, 3) for c in space.interior_point], "area_m2": round(space.area_m2, 2),
                "materials": list(space.wall_materials), "glazed": space.glazed_fraction,
                "hazard": space.id in planner.conditions.hazards,
                "last_scanned_s": planner.conditions.last_scanned_s.get(space.id),
                "outline": polygon_to_coords(space.footprint),
            }
            for space in (smap.space(str(n)) for n in smap.graph.nodes) if _on(storey, space.storey)
        ],
        "passages": [
            {
                "edge": edge_id, "door": p.door, "from": p.tail, "to": p.head, "approach": p.approach,
                "connector": p.connector or None,
                "travel_m": round(p.travel_m, 3),
                "weight": None if math.isinf(planner.passage_weight(edge_id)) else round(planner.passage_weight(edge_id), 4),
                "closed": p.door in planner.conditions.closed_doors,
            }
            for edge_id, p in smap.passages.items() if _on(storey, storey_of(p.tail), storey_of(p.head))
        ],
        "impassable_doors": [
            {"id": d, "name": building.door(d).name, "reason": why} for d, why in smap.impassable.items()
        ],
        "vertical_connections": [
            {"id": v.id, "name": v.name, "kind": v.kind, "storey": v.storey, "space": space,
             "landings": [{"storey": x.storey, "space": x.space} for x in v.landings],
             "robot_cannot": smap.unclimbable.get(v.id)}
            for v, space in smap.vertical_connections if _on(storey, v.storey, *(x.storey for x in v.landings))
        ],
        "notes": list(smap.notes),
    }


def route_graph_geojson(planner: RoomPlanner, storey: str | None = None) -> dict[str, Any]:
    """A Nav2 Route Server graph: Point nodes at room interiors and door centres, directed
    MultiLineString edges room → door → room, costs split so that both halves of a passage add
    up to its weight. Passages that are closed now, or lead into a construction zone, are left out.
    IDs are unique unsigned integers across nodes and edges, as the route server requires.

    Of the whole building, or of ``storey`` (a GlobalId), the one map a Route Server graph lies on: its
    rooms and the doors between them; a room from which a stair, ramp or lift leaves the storey lists
    them in its metadata (``"connectors"``: id, kind, the storeys it reaches), as no edge can.
    """
    building = planner.map.building
    nodes = _route_nodes(planner.map, storey)
    features = [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [round(xy[0], 4), round(xy[1], 4)]},
         "properties": {"id": number, "frame": "map", "metadata": metadata}}
        for number, (xy, metadata) in enumerate(nodes.values())
    ]
    node_ids = {key: number for number, key in enumerate(nodes)}
    for next_id, ((start, end), (cost, metadata)) in enumerate(_route_halves(planner, nodes).items(), len(nodes)):
        a, b = nodes[start][0], nodes[end][0]
        features.append({
            "type": "Feature",
            "geometry": {"type": "MultiLineString",
                         "coordinates": [[[round(a[0], 4), round(a[1], 4)], [round(b[0], 4), round(b[1], 4)]]]},
            "properties": {"id": next_id, "startid": node_ids[start], "endid": node_ids[end],
                           "cost": round(cost, 4), "overridable": True, "metadata": metadata},
        })
    where = "" if storey is None else f", {building.storey(storey).name}"
    return {"type": "FeatureCollection", "name": f"bimnav route graph: {building.name}{where}", "features": features}


_Nodes = dict[str, tuple[tuple[float, float], dict[str, Any]]]


def _route_nodes(smap: SemanticMap, storey: str | None) -> _Nodes:
    """The graph's nodes in ID order, rooms first, then doors: ``key → (position, metadata)``."""
    building = smap.building
    nodes: _Nodes = {}
    leaving: dict[str, list[dict[str, Any]]] = {}
    for passage in smap.passages.values():
        if passage.connector and smap.space(passage.tail).storey != smap.space(passage.head).storey:
            leaving.setdefault(passage.tail, []).append(
                {"id": passage.door, "kind": passage.connector, "to_storey": smap.space(passage.head).storey or ""})
    for space_id in map(str, smap.graph.nodes):
        space = smap.space(space_id)
        if not _on(storey, space.storey):
            continue
        nodes[space_id] = (space.interior_point, {
            "kind": "room", "global_id": space.id, "name": space.name, "long_name": space.long_name,
            "storey": space.storey or "", "area_m2": round(space.area_m2, 2), "glazed": space.glazed_fraction,
            "materials": list(space.wall_materials),
        } | ({"connectors": leaving[space_id]} if space_id in leaving and storey is not None else {}))
    here = {p.door for p in smap.passages.values() if _on(storey, smap.space(p.tail).storey)}
    for door_id in smap.door_passages:
        if door_id not in here:
            continue
        door = building.door(door_id)
        nodes[door_id] = (door.centre, {
            "kind": "door", "global_id": door.id, "name": door.name, "operation": door.operation,
            "width_m": round(door.width_m, 3), "one_way": door.one_way,
        })
    return nodes


def _route_halves(planner: RoomPlanner, nodes: _Nodes) -> dict[tuple[str, str], tuple[float, dict[str, Any]]]:
    """The edges room → door and door → room with their costs: the first leg's share of the passage's
    weight, and the rest (the cheaper where two passages share a half)."""
    smap = planner.map
    weights = planner.profile.as_dict()
    halves: dict[tuple[str, str], tuple[float, dict[str, Any]]] = {}
    for edge_id, passage in smap.passages.items():
        total = planner.passage_weight(edge_id)
        if math.isinf(total) or passage.connector:  # a Route Server graph lies on one map: no change of storeys
            continue
        if passage.tail not in nodes or passage.head not in nodes:  # another storey's
            continue
        door_xy = nodes[passage.door][0]
        first_leg = math.dist(smap.interior(passage.tail), passage.before) + math.dist(passage.before, door_xy)
        entry = weights["distance"] * distance_term(first_leg, smap.typical_travel_m) + weights["door"] * passage.door_cost
        metadata = {"door": passage.door, "approach": passage.approach, "passage_weight": round(total, 4)}
        for key, cost in (((passage.tail, passage.door), entry), ((passage.door, passage.head), total - entry)):
            if key not in halves or cost < halves[key][0]:
                halves[key] = (max(0.0, cost), metadata)
    return halves
