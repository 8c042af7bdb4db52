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

import numpy as np
import shapely
from shapely.geometry import Point

from bimnav.building import Building, Door, Space, VerticalConnection
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.semantic.hypergraph import Hypergraph
from bimnav.semantic.weights import area_term, connector_term, door_term, material_term

DOOR_APPROACH_M = 0.4  # the waypoints before and after a door stand this far past the wall faces
DOOR, CONNECTOR, HANDOVER = 0, 1, 2  # what a passage goes through (PassageArrays.kind)
APPROACHES = ("none", "push", "pull")  # how a passage meets its door's panel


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
class PassageArrays:
    """The passages as flat arrays, indexed by hyperedge id (what the planner prices and routes read).

    ``tail``/``head``: node indices, in the hypergraph's node order; ``door``: an index into
    ``door_keys`` (door GlobalIds, and connection ids for changes of storeys, whose ``key_kind`` is the
    passage's connector: ``lift``, ``stair``, ``ramp`` or ``handover``; "" for a door); ``centre``: the
    door's centre (NaN over a change of storeys)."""

    tail: np.ndarray
    head: np.ndarray
    travel_m: np.ndarray
    door_cost: np.ndarray
    before: np.ndarray  # (m, 2)
    after: np.ndarray
    centre: np.ndarray
    kind: np.ndarray  # DOOR, CONNECTOR or HANDOVER
    door: np.ndarray
    door_keys: list[str]
    key_kind: list[str]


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
            arrays = self.__dict__["_arrays"] = _arrays_of(self)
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
    (:func:`_door_geometry`), the hyperedges added in one go, the :class:`Passage` objects made only when
    someone reads them (:class:`Passages`); the same passages, to the bit, as one door at a time."""
    graph = Hypergraph()
    spaces = building.spaces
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
    door_passages: dict[str, list[int]] = {}
    impassable: dict[str, str] = {}
    notes: list[str] = []
    rows: list[Door] = []  # a door per passage through it
    ordinal: list[int] = []  # and its place in ``passed``, the doors with passages
    passed: list[Door] = []
    tails: list[str] = []
    heads: list[str] = []
    nodes = graph.nodes
    for door in building.passages:
        joined = [s for s in door.spaces if s in nodes]
        if len(joined) < 2:
            continue
        reason = _impassable_reason(door, robot)
        if reason:
            impassable[door.id] = reason
            continue
        if len(joined) > 2:
            labels = ", ".join(nodes[s]["label"] for s in joined)
            notes.append(f"door {door.label} joins {len(joined)} spaces ({labels}): "
                         "passable between each pair")
        k = len(passed)
        if len(joined) == 2 and not door.one_way and joined[0] != joined[1]:  # _directions' plain case
            one, other = joined
            first = len(rows)
            door_passages.setdefault(door.id, []).extend((first, first + 1))
            passed.append(door)
            rows += (door, door)
            ordinal += (k, k)
            tails += (one, other)
            heads += (other, one)
            continue
        directions = _directions(door, joined, notes)
        if directions:
            passed.append(door)
        for tail, head in directions:
            door_passages.setdefault(door.id, []).append(len(rows))
            rows.append(door)
            ordinal.append(k)
            tails.append(tail)
            heads.append(head)
    order = {v: i for i, v in enumerate(nodes)}
    tail_index = np.fromiter(map(order.__getitem__, tails), np.int64, len(tails))
    head_index = np.fromiter(map(order.__getitem__, heads), np.int64, len(heads))
    interior = np.array([attrs["interior"] for attrs in nodes.values()], float).reshape(len(nodes), 2)
    doors = _door_geometry(passed, np.array(ordinal, np.int64), tail_index, head_index, interior, order)
    graph.add_single_tail_hyperedges(tails, heads, 1.0, [{"door": d.id} for d in rows])
    typical = statistics.median(doors["travel"]) if rows else 1.0
    verticals = [(v, _space_at(building.spaces, v)) for v in building.vertical_connections]
    connector_passages: dict[str, list[int]] = {}
    unclimbable: dict[str, str] = {}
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
    arrays, passages = _passage_arrays(order, rows, tails, heads, tail_index, head_index, doors, lifts)
    smap = SemanticMap(building, graph, passages, door_passages, impassable, verticals,
                       typical_travel_m=max(typical, 1e-6), large_room_m2=large_room, notes=notes,
                       connector_passages=connector_passages, unclimbable=unclimbable)
    smap.__dict__["_arrays"] = arrays
    return smap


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


def _door_geometry(passed: list[Door], ordinal: np.ndarray, tail: np.ndarray, head: np.ndarray,
                   interior: np.ndarray, order: dict) -> dict:
    """Each door passage's waypoints before and after its door, travel, approach and door cost, for all at
    once: what ``_passage`` computed one at a time, term for term on arrays (its distances by ``math.dist``).

    ``passed``: the doors, ``ordinal``: each passage's door among them; ``tail``/``head``: node indices
    into ``interior``; ``order``: node -> index."""
    m, k = len(ordinal), len(passed)
    a, b = interior[tail], interior[head]
    centre = np.array([d.centre for d in passed], float).reshape(k, 2)[ordinal]
    normal = np.array([d.normal for d in passed], float).reshape(k, 2)[ordinal]
    thickness = np.array([d.wall_thickness_m for d in passed], float)[ordinal]
    cx, cy, nx, ny = centre[:, 0], centre[:, 1], normal[:, 0], normal[:, 1]
    side = (b[:, 0] - cx) * nx + (b[:, 1] - cy) * ny - ((a[:, 0] - cx) * nx + (a[:, 1] - cy) * ny)
    sign = np.where(side >= 0, 1.0, -1.0)
    reach = thickness / 2 + DOOR_APPROACH_M
    before = np.column_stack((cx - sign * reach * nx, cy - sign * reach * ny)).reshape(m, 2)
    after = np.column_stack((cx + sign * reach * nx, cy + sign * reach * ny)).reshape(m, 2)
    dist = math.dist
    before_l, after_l, a_l, b_l = before.tolist(), after.tolist(), a.tolist(), b.tolist()
    travel = [x + y + z for x, y, z in zip(map(dist, a_l, before_l), map(dist, before_l, after_l), map(dist, after_l, b_l))]
    # approach: 0 'none' (no swing side), 1 'push' (into the swing side), 2 'pull'
    swing = np.array([-1 if d.swing_space is None else order.get(d.swing_space, -2) for d in passed], np.int64)
    swing = swing.reshape(k)[ordinal]
    approach = np.where(swing == -1, 0, np.where(head == swing, 1, 2))
    operations: dict[str, int] = {}
    kind = np.array([operations.setdefault(d.operation, len(operations)) for d in passed], np.int64).reshape(k)
    costs = np.array([[door_term(op, ap) for ap in APPROACHES] for op in operations], float).reshape(len(operations), 3)
    return {"before": before, "after": after, "centre": centre, "travel": travel, "approach": approach,
            "cost": costs[kind[ordinal], approach]}


def _passage_arrays(order: dict, rows: list[Door], tails: list[str], heads: list[str], tail: np.ndarray,
                    head: np.ndarray, doors: dict, lifts: list[Passage]) -> tuple[PassageArrays, Passages]:
    """The arrays of the door passages (``rows``, in edge order) and then the changes of storeys
    (``lifts``), and the passages they stand for."""
    keys: dict[str, int] = {}
    key_kind: list[str] = []
    for door in rows:
        if door.id not in keys:
            keys[door.id] = len(keys)
            key_kind.append("")
    for p in lifts:
        if p.door not in keys:
            keys[p.door] = len(keys)
            key_kind.append(p.connector)
    k = len(lifts)
    nan = np.full((k, 2), math.nan)
    before = np.concatenate((doors["before"], np.array([p.before for p in lifts], float).reshape(k, 2)))
    after = np.concatenate((doors["after"], np.array([p.after for p in lifts], float).reshape(k, 2)))
    arrays = PassageArrays(
        tail=np.concatenate((tail, np.array([order[p.tail] for p in lifts], np.int64))),
        head=np.concatenate((head, np.array([order[p.head] for p in lifts], np.int64))),
        travel_m=np.array(doors["travel"] + [p.travel_m for p in lifts], float),
        door_cost=np.concatenate((doors["cost"], np.array([p.door_cost for p in lifts], float))),
        before=before, after=after, centre=np.concatenate((doors["centre"], nan)),
        kind=np.array([DOOR] * len(rows) + [HANDOVER if p.connector == "handover" else CONNECTOR for p in lifts],
                      np.int8),
        door=np.array([keys[d.id] for d in rows] + [keys[p.door] for p in lifts], np.int64),
        door_keys=list(keys), key_kind=key_kind)
    passages = Passages(rows, tails, heads, doors, lifts)
    return arrays, passages


class Passages(Mapping[int, Passage]):
    """The map's passages by hyperedge id, each :class:`Passage` made when first read (a map of 100,000
    rooms has some 240,000 of them, and a route reads its few through flat arrays)."""

    def __init__(self, rows: list[Door], tails: list[str], heads: list[str], doors: dict, lifts: list[Passage]):
        self._rows, self._tails, self._heads = rows, tails, heads
        self._doors = doors
        self._lifts = lifts
        self._made: dict[int, Passage] = {}

    def __getitem__(self, edge_id: int) -> Passage:
        made = self._made.get(edge_id)
        if made is not None:
            return made
        m = len(self._rows)
        if not isinstance(edge_id, (int, np.integer)) or not 0 <= edge_id < m + len(self._lifts):
            raise KeyError(edge_id)
        if edge_id >= m:
            return self._lifts[edge_id - m]
        d = self._doors
        before, after = d["before"][edge_id].tolist(), d["after"][edge_id].tolist()
        made = self._made[edge_id] = Passage(self._rows[edge_id].id, self._tails[edge_id], self._heads[edge_id],
                                             APPROACHES[d["approach"][edge_id]], d["travel"][edge_id],
                                             (before[0], before[1]), (after[0], after[1]),
                                             d["cost"][edge_id].item())
        return made

    def __iter__(self) -> Iterator[int]:
        return iter(range(len(self._rows) + len(self._lifts)))

    def __len__(self) -> int:
        return len(self._rows) + len(self._lifts)

    def __contains__(self, edge_id: object) -> bool:
        return isinstance(edge_id, (int, np.integer)) and bool(0 <= edge_id < len(self))

    def __repr__(self) -> str:
        return f"Passages({len(self)})"


def _arrays_of(smap: SemanticMap) -> PassageArrays:
    passages = list(smap.passages.values())
    if list(smap.passages) != list(range(len(passages))) or len(passages) != len(smap.graph._head):
        raise ValueError("a semantic map's passages are its hyperedges, numbered from 0")
    index = {v: i for i, v in enumerate(smap.graph.nodes)}
    keys: dict[str, int] = {}
    key_kind: list[str] = []
    for p in passages:
        if p.door not in keys:
            keys[p.door] = len(keys)
            key_kind.append(p.connector)
    doors = {d.id: d for d in smap.building.passages}
    nan = (math.nan, math.nan)
    m = len(passages)

    def points(values) -> np.ndarray:
        return np.array(values, float).reshape(m, 2)

    return PassageArrays(
        tail=np.array([index[p.tail] for p in passages], np.int64),
        head=np.array([index[p.head] for p in passages], np.int64),
        travel_m=np.array([p.travel_m for p in passages], float),
        door_cost=np.array([p.door_cost for p in passages], float),
        before=points([p.before for p in passages]), after=points([p.after for p in passages]),
        centre=points([nan if p.connector else doors[p.door].centre for p in passages]),
        kind=np.array([HANDOVER if p.connector == "handover" else CONNECTOR if p.connector else DOOR
                       for p in passages], np.int8),
        door=np.array([keys[p.door] for p in passages], np.int64),
        door_keys=list(keys), key_kind=key_kind)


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
    point = vertical.footprint.representative_point()
    for space in spaces:
        if space.storey == vertical.storey and space.footprint.buffer(0.5).contains(Point(point)):
            return space.id
    return None


def _percentile(values: Sequence[float], q: float) -> float:
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, math.ceil(q / 100 * len(ordered)) - 1))
    return ordered[index]
