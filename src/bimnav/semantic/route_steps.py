"""What a room route reads of each passage, made once per map: the rooms and doors it names, the
distances along its waypoints, its changes of storeys, and the waypoints themselves (made when first read).

None of it depends on the weights or the site state; :class:`bimnav.semantic.planner.RoomPlanner` keeps
one :class:`RouteSteps` per map and builds each :class:`RoomRoute` from it.
"""

from __future__ import annotations

import math
from operator import attrgetter

import numpy as np

from bimnav.semantic.passage_table import DOOR, HANDOVER, PassageArrays
from bimnav.semantic.route import StoreyChange, Waypoint
from bimnav.semantic.semantic_map import SemanticMap


class RouteSteps:
    """The semantic map's nodes and passages as lists and arrays by node index and hyperedge id.

    ``gaps[e]`` are the distances along passage ``e``'s waypoints from the room left (``gap_count[e]`` of
    them: four through a door, three over a change of storeys); ``changes`` the changes of storeys by
    hyperedge id, their ``step`` 0 (a route sets it)."""

    def __init__(self, semantic_map: SemanticMap):
        self.map = semantic_map
        graph = semantic_map.graph
        arrays = self.arrays = semantic_map.passage_arrays()
        self.nodes: list = list(graph.nodes)
        self.node_index: dict = {v: i for i, v in enumerate(self.nodes)}
        attrs = [graph.nodes[v] for v in self.nodes]
        self.node_label = [a["label"] for a in attrs]
        self.material = np.array([a["material_cost"] for a in attrs], float)
        self.area = np.array([a["area_cost"] for a in attrs], float)
        self.interior = np.array([a["interior"] for a in attrs], float).reshape(len(attrs), 2)
        self.head_ids = [self.nodes[h] for h in arrays.head.tolist()]
        self.door_ids = [arrays.door_keys[d] for d in arrays.door.tolist()]
        self.door_index = {key: i for i, key in enumerate(arrays.door_keys)}
        doors = semantic_map.doors
        labels = map(attrgetter("label"), (doors[key] for key, kind in zip(arrays.door_keys, arrays.key_kind) if not kind))
        key_labels = [f"{semantic_map.building.connection(key).label} ({kind})" if kind else next(labels)
                      for key, kind in zip(arrays.door_keys, arrays.key_kind)]
        self.door_labels = [key_labels[d] for d in arrays.door.tolist()]
        self.head_labels = [self.node_label[h] for h in arrays.head.tolist()]
        self.handover = arrays.kind == HANDOVER
        self.gaps, self.gap_count = self._route_gaps(arrays)
        self._points: list[tuple[Waypoint, ...] | None] = [None] * len(arrays.head)  # made when first read
        self.changes: dict[int, StoreyChange] = {e: self._storey_change(e) for e in np.flatnonzero(arrays.kind).tolist()}

    def waypoints(self, start: str, edges: list[int]) -> tuple[Waypoint, ...]:
        """The route's waypoints: the start room's interior point, then each passage's (before, at and
        after its door, the room entered; or the connection's two landings and the room)."""
        x, y = self.interior[self.node_index[start]].tolist()
        points = [Waypoint(x, y, "room", start)]
        made = self._points
        for e in edges:
            step = made[e]
            if step is None:
                step = made[e] = self._step_points(e)
            points += step
        return tuple(points)

    def _step_points(self, e: int) -> tuple[Waypoint, ...]:
        a = self.arrays
        door, head = self.door_ids[e], self.head_ids[e]
        (bx, by), (ax, ay) = a.before[e].tolist(), a.after[e].tolist()
        hx, hy = self.interior[a.head[e]].tolist()
        if a.kind[e]:
            return (Waypoint(bx, by, "connector_start", door), Waypoint(ax, ay, "connector_end", door),
                    Waypoint(hx, hy, "room", head))
        cx, cy = a.centre[e].tolist()
        return (Waypoint(bx, by, "door_before", door), Waypoint(cx, cy, "door", door),
                Waypoint(ax, ay, "door_after", door), Waypoint(hx, hy, "room", head))

    def _route_gaps(self, a: PassageArrays) -> tuple[np.ndarray, np.ndarray]:
        """The distances along each passage's waypoints, from the room left (math.dist, as a route's length
        has always been summed from): four through a door, three over a change of storeys (the middle one
        the rise, what its travel leaves)."""
        tails = self.interior[a.tail].tolist()
        heads = self.interior[a.head].tolist()
        before, after, centre = a.before.tolist(), a.after.tolist(), a.centre.tolist()
        dist = math.dist
        first = list(map(dist, tails, before))
        last = list(map(dist, after, heads))
        gaps = np.zeros((len(a.head), 4))
        gaps[:, 0] = first
        door = a.kind == DOOR
        middle = np.array(list(map(dist, before, centre)) if len(before) else [], float)
        beyond = np.array(list(map(dist, centre, after)) if len(before) else [], float)
        gaps[door, 1] = middle[door]
        gaps[door, 2] = beyond[door]
        gaps[door, 3] = np.asarray(last)[door] if len(last) else 0.0
        lifts = np.flatnonzero(~door)
        for e in lifts.tolist():
            gaps[e, 1] = a.travel_m[e].item() - first[e] - last[e]
            gaps[e, 2] = last[e]
        return gaps, np.where(door, 4, 3).astype(np.int64)

    def _storey_change(self, e: int) -> StoreyChange:
        a, smap = self.arrays, self.map
        connection = smap.building.connection(self.door_ids[e])
        tail, head = smap.graph.nodes[self.nodes[a.tail[e]]], smap.graph.nodes[self.head_ids[e]]
        names = {s.id: s.name for s in smap.building.storeys}
        before, after = tuple(a.before[e].tolist()), tuple(a.after[e].tolist())
        return StoreyChange(0, self.door_ids[e], a.key_kind[a.door[e]], connection.label, tail["storey"],
                            head["storey"], before, after, names.get(tail["storey"], ""), names.get(head["storey"], ""))
