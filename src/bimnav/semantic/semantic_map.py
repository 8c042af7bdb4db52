"""Building → SemanticMap: the directed B-hypergraph the room planner searches.

The mapping (paper §3.1.1, extended):

- **Nodes** are spaces, keyed by GlobalId, carrying name, long name, storey, interior point,
  area, wall materials and glazed share. Scan age and hazards are site state, applied by the
  planner, not baked into the map.
- **Hyperedges** are door passages, each with one tail (the room left) and one head (the room
  entered): a two-way door gives two, one per direction, priced differently when its panel is
  pushed one way and pulled the other; a one-way door gives only the passage into the space its
  panel swings to. A door that touches more than two spaces (a model artefact, or a door onto a
  space drawn inside another) gives a passage between every ordered pair of them, and a note.
- **Impassable doors** — narrower than the robot plus its margin on both sides, or revolving —
  give no passage; the map lists them with the reason.
- **Vertical connections** (stairs, ramps, lifts) join the spaces they open onto on each storey
  (their landings): a passage each way between landings next to each other (a lift: between any two of
  its floors), if the robot's profile climbs that kind (``RobotSpec.climbs``). One it does not climb
  gives *hand-over* passages instead — an operator carries the robot — which the planner leaves
  closed unless the operator allows hand-overs; the map lists such connections with the reason.

Weights are not stored here: :class:`bimnav.semantic.planner.RoomPlanner` prices each passage
from the static terms precomputed here and the site state of the moment.
"""

from __future__ import annotations

import gc
import math
import statistics
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Point

from bimnav.building import Building, Door, Space, VerticalConnection
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.semantic.hypergraph import Hypergraph
from bimnav.semantic.passage_table import Passage, PassageArrays, arrays_of, door_geometry, passage_arrays
from bimnav.semantic.weights import area_term, connector_term, material_term


@dataclass
class SemanticMap:
    """The rooms-and-doors hypergraph of one building, with what the planner needs to price it."""

    building: Building
    graph: Hypergraph
    passages: Mapping[int, Passage]  # by hyperedge id (the map's are made when read: Passages)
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

    @property
    def doors(self) -> dict[str, Door]:
        """The building's doors by GlobalId (as ``building.door(id)`` finds them, without its name indexes)."""
        doors = self.__dict__.get("_doors")
        if doors is None:
            doors = self.__dict__["_doors"] = {d.id: d for d in self.building.passages}
        return doors

    def passage_arrays(self) -> PassageArrays:
        """:attr:`passages` as flat arrays (made once)."""
        arrays = self.__dict__.get("_arrays")
        if arrays is None:
            arrays = self.__dict__["_arrays"] = arrays_of(self)
        return arrays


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
    """The map, on arrays: the door passages' geometry and costs computed for all of them at once
    (:func:`door_geometry`), the hyperedges added in one go, the :class:`Passage` objects made only when
    someone reads them (:class:`Passages`); the same passages, to the bit, as one door at a time."""
    graph = Hypergraph()
    large_room = _add_rooms(graph, building.spaces)
    nodes = graph.nodes
    doors = _DoorRows()
    for door in building.passages:
        doors.add(door, [s for s in door.spaces if s in nodes], robot, nodes)
    order = {v: i for i, v in enumerate(nodes)}
    tail_index = np.fromiter(map(order.__getitem__, doors.tails), np.int64, len(doors.tails))
    head_index = np.fromiter(map(order.__getitem__, doors.heads), np.int64, len(doors.heads))
    interior = np.array([attrs["interior"] for attrs in nodes.values()], float).reshape(len(nodes), 2)
    geometry = door_geometry(doors.passed, np.array(doors.ordinal, np.int64), tail_index, head_index, interior, order)
    graph.add_single_tail_hyperedges(doors.tails, doors.heads, 1.0, [{"door": d.id} for d in doors.rows])
    typical = statistics.median(geometry["travel"]) if doors.rows else 1.0
    verticals = [(v, _space_at(building.spaces, v)) for v in building.vertical_connections]
    connector_passages: dict[str, list[int]] = {}
    unclimbable: dict[str, str] = {}
    lifts = _add_connections(graph, building, robot, connector_passages, unclimbable)
    arrays, passages = passage_arrays(order, doors.rows, doors.tails, doors.heads, tail_index, head_index,
                                      geometry, lifts)
    smap = SemanticMap(building, graph, passages, doors.passages, doors.impassable, verticals,
                       typical_travel_m=max(typical, 1e-6), large_room_m2=large_room, notes=doors.notes,
                       connector_passages=connector_passages, unclimbable=unclimbable)
    smap.__dict__["_arrays"] = arrays
    return smap


def _add_rooms(graph: Hypergraph, spaces: Sequence[Space]) -> float:
    """The spaces as the graph's nodes, with their static terms; returns the large-room area (m², the 95th
    percentile) the area term is scaled by."""
    footprints = np.array([s.footprint for s in spaces], dtype=object)
    area_list = shapely.area(footprints).tolist() if spaces else []
    large_room = _percentile(area_list or [1.0], 95) or 1.0
    interiors = _interior_points(spaces, footprints)
    graph.add_nodes((space.id, {
        "space": space, "name": space.name, "long_name": space.long_name, "label": space.label,
        "storey": space.storey, "interior": interior, "area_m2": area,
        "materials": space.wall_materials, "glazed": space.glazed_fraction,
        "material_cost": material_term(space.glazed_fraction), "area_cost": area_term(area, large_room),
    }) for space, area, interior in zip(spaces, area_list, interiors))
    return large_room


@dataclass
class _DoorRows:
    """The door passages as they are found, one row each, in edge order."""

    passages: dict[str, list[int]] = field(default_factory=dict)  # door id -> its edge ids
    impassable: dict[str, str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    rows: list[Door] = field(default_factory=list)  # a door per passage through it
    ordinal: list[int] = field(default_factory=list)  # and its place in ``passed``, the doors with passages
    passed: list[Door] = field(default_factory=list)
    tails: list[str] = field(default_factory=list)
    heads: list[str] = field(default_factory=list)

    def add(self, door: Door, joined: list[str], robot: RobotSpec, nodes: Mapping[Any, dict]) -> None:
        """The passages through ``door``, which touches the spaces ``joined`` (those in the map)."""
        if len(joined) < 2:
            return
        reason = _impassable_reason(door, robot)
        if reason:
            self.impassable[door.id] = reason
            return
        if len(joined) > 2:
            labels = ", ".join(nodes[s]["label"] for s in joined)
            self.notes.append(f"door {door.label} joins {len(joined)} spaces ({labels}): "
                              "passable between each pair")
        k = len(self.passed)
        if len(joined) == 2 and not door.one_way and joined[0] != joined[1]:  # _directions' plain case
            one, other = joined
            first = len(self.rows)
            self.passages.setdefault(door.id, []).extend((first, first + 1))
            self.passed.append(door)
            self.rows += (door, door)
            self.ordinal += (k, k)
            self.tails += (one, other)
            self.heads += (other, one)
            return
        directions = _directions(door, joined, self.notes)
        if directions:
            self.passed.append(door)
        for tail, head in directions:
            self.passages.setdefault(door.id, []).append(len(self.rows))
            self.rows.append(door)
            self.ordinal.append(k)
            self.tails.append(tail)
            self.heads.append(head)


def _add_connections(graph: Hypergraph, building: Building, robot: RobotSpec,
                     connector_passages: dict[str, list[int]], unclimbable: dict[str, str]) -> list[Passage]:
    """The stairs, ramps and lifts as passages between their landings (hand-overs where the robot does not
    climb them), added to ``graph`` after the doors; fills ``connector_passages`` and ``unclimbable``."""
    elevations = {s.id: s.elevation_m for s in building.storeys}
    lifts: list[Passage] = []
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
                lifts.append(Passage(connection.id, tail, head, "none", travel, a.point, b.point,
                                     connector_term(kind), kind))
                connector_passages.setdefault(connection.id, []).append(edge_id)
    return lifts


def _interior_points(spaces: Sequence[Space], footprints: np.ndarray) -> list[tuple[float, float]]:
    """Each space's :attr:`Space.interior_point`, the plain cases all at once.

    ``interior_point`` is the centroid whenever it lies inside the room and at least half the pole of
    inaccessibility's clearance from the walls. That clearance is at most the largest inscribed circle's
    radius, itself at most ``sqrt(area / pi)`` and half the bounding box's narrower side: a valid polygon
    whose centroid is inside and clears half of that bound (as every convex room's does, by a margin)
    gets its centroid without the pole being searched for. The others ask the space.
    """
    if not spaces:
        return []
    plain = (shapely.get_type_id(footprints) == shapely.GeometryType.POLYGON) & shapely.is_valid(footprints)
    plain &= ~shapely.is_empty(footprints)
    centroids = shapely.centroid(footprints)
    bounds = shapely.bounds(footprints)
    with np.errstate(invalid="ignore"):
        radius = np.minimum(np.sqrt(shapely.area(footprints) / math.pi),
                            np.minimum(bounds[:, 2] - bounds[:, 0], bounds[:, 3] - bounds[:, 1]) / 2)
        clear = shapely.distance(shapely.boundary(footprints), centroids)
        plain &= shapely.contains(footprints, centroids) & (clear >= 0.5 * radius * (1 + 1e-6))
    xs, ys = shapely.get_x(centroids).tolist(), shapely.get_y(centroids).tolist()
    return [(x, y) if ok else space.interior_point for space, ok, x, y in zip(spaces, plain.tolist(), xs, ys)]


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


def _space_at(spaces: Sequence[Space], vertical: VerticalConnection) -> str | None:
    point = Point(vertical.footprint.representative_point())
    for space in spaces:
        # a space farther than 0.5 m is outside its buffer (which lies inside the true offset): no buffer made
        if space.storey == vertical.storey and space.footprint.distance(point) <= 0.5 \
                and space.footprint.buffer(0.5).contains(point):
            return space.id
    return None


def _percentile(values: Sequence[float], q: float) -> float:
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, math.ceil(q / 100 * len(ordered)) - 1))
    return ordered[index]
