"""The semantic map as it was built before its passages were computed on arrays (bimnav at f8c3ece,
``semantic/semantic_map.py``, verbatim below this docstring): the reference the map is compared with,
passage for passage and to the bit."""

from __future__ import annotations

import gc
import math
import statistics
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

from shapely.geometry import Point

from bimnav.building import Building, Door, Space, VerticalConnection
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.semantic.hypergraph import Hypergraph
from bimnav.semantic.weights import area_term, connector_term, door_term, material_term

DOOR_APPROACH_M = 0.4  # the waypoints before and after a door stand this far past the wall faces


@dataclass(frozen=True)
class Passage:
    """Going from one space into another through a door: one hyperedge of the map."""

    door: str
    tail: str
    head: str
    approach: str  # 'push', 'pull' or 'none'
    travel_m: float  # tail's interior point -> door centre -> head's interior point
    before: tuple[float, float]  # a waypoint just before the door, on the tail's side
    after: tuple[float, float]  # and just after it, on the head's side
    door_cost: float  # door_term (connector_term for a change of storeys), precomputed
    connector: str = ""  # a change of storeys: 'lift', 'stair', 'ramp' or 'handover' (``door`` is the connection)


@dataclass
class SemanticMap:
    """The rooms-and-doors hypergraph of one building, with what the planner needs to price it."""

    building: Building
    graph: Hypergraph
    passages: dict[int, Passage]
    door_passages: dict[str, list[int]]
    impassable: dict[str, str]
    vertical_connections: list[tuple[VerticalConnection, str | None]]
    typical_travel_m: float
    large_room_m2: float
    notes: list[str] = field(default_factory=list)
    connector_passages: dict[str, list[int]] = field(default_factory=dict)  # by connection id
    unclimbable: dict[str, str] = field(default_factory=dict)  # connection id -> why the robot cannot take it

    def space(self, space_id: str) -> Space:
        return self.graph.nodes[space_id]["space"]

    def interior(self, space_id: str) -> tuple[float, float]:
        return self.graph.nodes[space_id]["interior"]


def build_semantic_map(building: Building, *, robot: RobotSpec = JACKAL) -> SemanticMap:
    """The semantic map of ``building`` for ``robot`` (the doors it fits through, the stairs, ramps and
    lifts it climbs)."""
    with no_cycle_collection():
        return _build(building, robot)


@contextmanager
def no_cycle_collection() -> Iterator[None]:
    """The cyclic garbage collector paused: a map allocates a few objects per room and passage and
    keeps them all, so each of the collector's passes over the growing heap finds nothing to free,
    yet at 50,000 rooms they took 45 % of the build."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _build(building: Building, robot: RobotSpec) -> SemanticMap:
    graph = Hypergraph()
    areas = [s.area_m2 for s in building.spaces] or [1.0]
    large_room = _percentile(areas, 95) or 1.0
    for space in building.spaces:
        graph.add_node(
            space.id, space=space, name=space.name, long_name=space.long_name, label=space.label,
            storey=space.storey, interior=space.interior_point, area_m2=space.area_m2,
            materials=space.wall_materials, glazed=space.glazed_fraction,
            material_cost=material_term(space.glazed_fraction), area_cost=area_term(space.area_m2, large_room),
        )
    passages: dict[int, Passage] = {}
    door_passages: dict[str, list[int]] = {}
    impassable: dict[str, str] = {}
    notes: list[str] = []
    for door in building.passages:
        reason = _impassable_reason(door, robot)
        spaces = [s for s in door.spaces if s in graph]
        if len(spaces) < 2:
            continue
        if reason:
            impassable[door.id] = reason
            continue
        if len(spaces) > 2:
            labels = ", ".join(graph.nodes[s]["label"] for s in spaces)
            notes.append(f"door {door.label} joins {len(spaces)} spaces ({labels}): "
                         "passable between each pair")
        for tail, head in _directions(door, spaces, notes):
            passage = _passage(door, tail, head, graph)
            edge_id = graph.add_hyperedge([tail], head, 1.0, door=door.id)
            passages[edge_id] = passage
            door_passages.setdefault(door.id, []).append(edge_id)
    typical = statistics.median(p.travel_m for p in passages.values()) if passages else 1.0
    verticals = [(v, _space_at(building.spaces, v)) for v in building.vertical_connections]
    connector_passages: dict[str, list[int]] = {}
    unclimbable: dict[str, str] = {}
    elevations = {s.id: s.elevation_m for s in building.storeys}
    for connection in building.vertical_connections:
        landings = [x for x in connection.landings if x.space in graph]
        if len(landings) < 2:
            continue
        kind = connection.kind if connection.kind in robot.climbs else "handover"
        if kind == "handover":
            unclimbable[connection.id] = (f"the robot ({robot.name}) climbs "
                                          f"{' and '.join(_plural(k) for k in robot.climbs) or 'nothing'}")
        pairs = (list(zip(landings, landings[1:])) if connection.kind != "lift"
                 else [(a, b) for i, a in enumerate(landings) for b in landings[i + 1:]])
        for low, high in pairs:
            if low.space == high.space:
                continue
            for a, b in ((low, high), (high, low)):
                rise = abs(elevations.get(b.storey, 0.0) - elevations.get(a.storey, 0.0))
                tail, head = str(a.space), str(b.space)
                travel = (math.dist(graph.nodes[tail]["interior"], a.point) + rise
                          + math.dist(b.point, graph.nodes[head]["interior"]))
                edge_id = graph.add_hyperedge([tail], head, 1.0, door=connection.id)
                passages[edge_id] = Passage(connection.id, tail, head, "none", travel, a.point, b.point,
                                            connector_term(kind), kind)
                connector_passages.setdefault(connection.id, []).append(edge_id)
    return SemanticMap(building, graph, passages, door_passages, impassable, verticals,
                       typical_travel_m=max(typical, 1e-6), large_room_m2=large_room, notes=notes,
                       connector_passages=connector_passages, unclimbable=unclimbable)


def _plural(kind: str) -> str:
    return {"stair": "stairs", "lift": "lifts", "ramp": "ramps"}.get(kind, kind)


def _impassable_reason(door: Door, robot: RobotSpec) -> str | None:
    if door.width_m < robot.min_door_width_m:
        return (f"{door.width_m:.2f} m wide, narrower than the robot's {robot.width_m:.2f} m "
                f"plus {robot.door_margin_m:.2f} m on each side")
    if "REVOLVING" in door.operation:
        return "a revolving door"
    return None


def _directions(door: Door, spaces: Sequence[str], notes: list[str]) -> list[tuple[str, str]]:
    pairs = [(a, b) for a in spaces for b in spaces if a != b]
    if not door.one_way:
        return pairs
    if door.swing_space in spaces:
        # A one-way door opens only one way: it is passed by pushing it, into the swing side.
        return [(a, b) for a, b in pairs if b == door.swing_space]
    notes.append(f"door {door.label} is one-way but its swing side is unknown: treated as two-way")
    return pairs


def _passage(door: Door, tail: str, head: str, graph: Hypergraph) -> Passage:
    a = graph.nodes[tail]["interior"]
    b = graph.nodes[head]["interior"]
    cx, cy = door.centre
    nx, ny = door.normal
    # Travel crosses the door towards the head's side of it.
    side = (b[0] - cx) * nx + (b[1] - cy) * ny - ((a[0] - cx) * nx + (a[1] - cy) * ny)
    sign = 1.0 if side >= 0 else -1.0
    reach = door.wall_thickness_m / 2 + DOOR_APPROACH_M
    before = (cx - sign * reach * nx, cy - sign * reach * ny)
    after = (cx + sign * reach * nx, cy + sign * reach * ny)
    if door.swing_space is None:
        approach = "none"
    else:
        approach = "push" if head == door.swing_space else "pull"
    travel = math.dist(a, before) + math.dist(before, after) + math.dist(after, b)
    return Passage(door.id, tail, head, approach, travel, before, after, door_term(door.operation, approach))


def _space_at(spaces: Sequence[Space], vertical: VerticalConnection) -> str | None:
    point = vertical.footprint.representative_point()
    for space in spaces:
        if space.storey == vertical.storey and space.footprint.buffer(0.5).contains(Point(point)):
            return space.id
    return None


def _percentile(values: Sequence[float], q: float) -> float:
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, math.ceil(q / 100 * len(ordered)) - 1))
    return ordered[index]
