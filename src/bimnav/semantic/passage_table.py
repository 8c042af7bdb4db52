"""The semantic map's passages: the :class:`Passage` value, and the flat arrays over all of them that the
planner prices and a route reads (:class:`PassageArrays`), made for every door at once."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from bimnav.building import Door
from bimnav.semantic.weights import door_term

if TYPE_CHECKING:
    from bimnav.semantic.semantic_map import SemanticMap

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


def door_geometry(passed: list[Door], ordinal: np.ndarray, tail: np.ndarray, head: np.ndarray,
                   interior: np.ndarray, order: dict) -> dict:
    """Each door passage's waypoints before and after its door, travel, approach and door cost, for all at
    once: what one passage at a time would compute, term for term on arrays (its distances by ``math.dist``).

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


def passage_arrays(order: dict, rows: list[Door], tails: list[str], heads: list[str], tail: np.ndarray,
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


def arrays_of(smap: SemanticMap) -> PassageArrays:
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
