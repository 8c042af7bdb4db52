"""The room planner: Gallo's Shortest Sum B-Tree over the semantic map, priced by live site state."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from bimnav.errors import NoRouteError, UnknownRoomError
from bimnav.semantic.landmarks import Landmarks
from bimnav.semantic.route import RoomRoute, Waypoint
from bimnav.semantic.sbt import b_tree_edges, shortest_b_tree
from bimnav.semantic.semantic_map import SemanticMap
from bimnav.semantic.weights import (
    DEFAULT_PROFILE,
    SCAN_HALF_LIFE_S,
    TERMS,
    WeightProfile,
    distance_term,
    hazard_term,
    scan_age_term,
)


@dataclass
class SiteConditions:
    """What the site says right now: construction zones, closed doors, when rooms were last scanned."""

    hazards: set[str] = field(default_factory=set)
    closed_doors: set[str] = field(default_factory=set)
    last_scanned_s: dict[str, float] = field(default_factory=dict)


class RoomPlanner:
    """Plans room routes on a :class:`SemanticMap` and keeps its weights in step with the site.

    Changes (a hazard flagged, a door closed, a room scanned, a weight moved) re-price only the
    passages they touch; the next :meth:`route` reflects them, with no rebuild from the IFC file.
    """

    def __init__(
        self,
        semantic_map: SemanticMap,
        *,
        profile: WeightProfile = DEFAULT_PROFILE,
        conditions: SiteConditions | None = None,
        scan_half_life_s: float = SCAN_HALF_LIFE_S,
    ):
        self.map = semantic_map
        self.profile = profile
        self.conditions = conditions or SiteConditions()
        self.scan_half_life_s = scan_half_life_s
        self._now_s = 0.0
        self._finite: dict[int, float] = {}
        self._landmarks: Landmarks | None = None
        self._reprice(self.map.passages)

    # -- live changes ---------------------------------------------------------------------------
    def set_profile(self, profile: WeightProfile) -> None:
        self.profile = profile
        self._landmarks = None  # their bounds hold for one profile's weights
        self._reprice(self.map.passages)

    def set_weight(self, term: str, value: float) -> None:
        self.set_profile(self.profile.with_weight(term, value))

    def set_hazard(self, space_id: str, flagged: bool = True) -> None:
        self._known_space(space_id)
        (self.conditions.hazards.add if flagged else self.conditions.hazards.discard)(space_id)
        self._reprice(self.map.graph.in_edges(space_id))

    def set_door_closed(self, door_id: str, closed: bool = True) -> None:
        self.map.building.door(door_id)  # raises UnknownDoorError
        (self.conditions.closed_doors.add if closed else self.conditions.closed_doors.discard)(door_id)
        self._reprice(self.map.door_passages.get(door_id, ()))

    def mark_scanned(self, space_id: str, when_s: float) -> None:
        self._known_space(space_id)
        self.conditions.last_scanned_s[space_id] = when_s
        self._reprice(self.map.graph.in_edges(space_id))

    # -- queries ------------------------------------------------------------------------------------
    def route(self, start: str, goal: str, *, now_s: float = 0.0, via: Sequence[str] = ()) -> RoomRoute:
        """The least-weight room route from ``start`` to ``goal`` (GlobalId, Name or LongName), through
        each of ``via`` in order. Raises :class:`NoRouteError` saying what cuts the way."""
        stops = [self.map.building.space(key).id for key in (start, *via, goal)]
        self._set_time(now_s)
        # A via room ends one leg and starts the next: count its own weight once.
        legs = [self._leg(a, b, count_start=i == 0) for i, (a, b) in enumerate(zip(stops, stops[1:]))]
        return _join(legs) if len(legs) > 1 else legs[0]

    def round_trip(self, start: str, goal: str, *, now_s: float = 0.0) -> tuple[RoomRoute, RoomRoute]:
        """There and back; the way back prefers rooms the way there did not scan (paper Fig. 12)."""
        outbound = self.route(start, goal, now_s=now_s)
        saved = dict(self.conditions.last_scanned_s)
        try:
            for room in outbound.rooms:
                self.mark_scanned(room, now_s)
            back = self.route(goal, start, now_s=now_s)
        finally:
            self.conditions.last_scanned_s = saved
            self._reprice(self.map.passages)
        return outbound, back

    def passage_weight(self, edge_id: int) -> float:
        """The weight a passage has now (hazards and closed doors included, as inf)."""
        return self.map.graph.weight(edge_id)

    # -- pricing ------------------------------------------------------------------------------------
    def _terms(self, edge_id: int, *, static_only: bool = False) -> dict[str, float]:
        passage = self.map.passages[edge_id]
        head = self.map.graph.nodes[passage.head]
        return {
            "distance": distance_term(passage.travel_m, self.map.typical_travel_m),
            "door": passage.door_cost,
            **self._room_terms(passage.head, head, static_only=static_only),
        }

    def _room_terms(self, space_id: str, node: dict, *, static_only: bool = False) -> dict[str, float]:
        """A room's node terms (Eq. 1); ``static_only`` leaves out site state (scans, hazards)."""
        terms = {"material": node["material_cost"], "area": node["area_cost"]}
        if static_only:
            return terms
        scanned = self.conditions.last_scanned_s.get(space_id)
        terms["scan_age"] = scan_age_term(None if scanned is None else self._now_s - scanned, self.scan_half_life_s)
        terms["hazard"] = hazard_term(space_id in self.conditions.hazards)
        return terms

    def _reprice(self, edge_ids: Iterable[int]) -> None:
        weights = self.profile.as_dict()
        graph = self.map.graph
        for edge_id in edge_ids:
            finite = sum(weights[t] * v for t, v in self._terms(edge_id).items())
            self._finite[edge_id] = finite
            passage = self.map.passages[edge_id]
            blocked = passage.door in self.conditions.closed_doors or passage.head in self.conditions.hazards
            graph.set_weight(edge_id, math.inf if blocked else finite)

    def _set_time(self, now_s: float) -> None:
        """Scan ages grow with time: re-price the passages into every scanned room."""
        self._now_s = now_s
        graph = self.map.graph
        self._reprice(e for room in self.conditions.last_scanned_s for e in graph.in_edges(room))

    # -- search ---------------------------------------------------------------------------------------
    def _leg(self, start: str, goal: str, *, count_start: bool = True) -> RoomRoute:
        if start == goal:
            return self._route_of(start, [], notes=(), count_start=count_start)
        potential = self._potential(goal, start)
        distance, predecessor = shortest_b_tree(self.map.graph, start, target=goal, potential=potential)
        notes: list[str] = []
        if goal not in distance:
            closed = self.conditions.closed_doors
            distance, predecessor = shortest_b_tree(
                self.map.graph, start, target=goal, potential=potential,
                weight=lambda e: None if self.map.passages[e].door in closed else self._finite[e],
            )
            if goal not in distance:
                raise NoRouteError(self._why_no_route(start, goal))
            crossed = [self._label(r) for r in self._hazards_on(predecessor, goal, start)]
            if crossed:
                notes.append("no route avoids the construction zones: this one enters " + ", ".join(crossed))
        edges = b_tree_edges(self.map.graph, predecessor, goal)
        return self._route_of(start, edges, notes=tuple(notes), count_start=count_start)

    def _potential(self, goal: str, start: str):
        """A consistent lower bound on the weight still to go, to steer SBT towards the goal (A*).

        Landmark bounds (ALT) on the weights without site state — which only ever adds cost —
        computed once per profile; on maps with multi-tail hyperedges, no potential at all.
        """
        if self.map.graph.has_multi_tail_edges():
            return None
        if self._landmarks is None:
            weights = self.profile.as_dict()
            base = {e: sum(weights[t] * v for t, v in self._terms(e, static_only=True).items())
                    for e in self.map.passages}
            self._landmarks = Landmarks(self.map.graph, base.__getitem__)
        return self._landmarks.potential(goal, start)

    def _hazards_on(self, predecessor, goal: str, start: str) -> list[str]:
        rooms = [start] + [self.map.passages[e].head for e in b_tree_edges(self.map.graph, predecessor, goal)]
        return [r for r in rooms if r in self.conditions.hazards]

    def _route_of(self, start: str, edges: list[int], *, notes: tuple[str, ...], count_start: bool) -> RoomRoute:
        nodes = self.map.graph.nodes
        rooms = [start]
        waypoints = [Waypoint(*self.map.interior(start), "room", start)]
        doors = []
        breakdown = {t: 0.0 for t in TERMS}
        weights = self.profile.as_dict()
        if count_start:  # Eq. 2 sums the weight of every room on the path, the first included
            for term, value in self._room_terms(start, nodes[start]).items():
                breakdown[term] += weights[term] * value
        for edge_id in edges:
            passage = self.map.passages[edge_id]
            for term, value in self._terms(edge_id).items():
                breakdown[term] += weights[term] * value
            doors.append(passage.door)
            rooms.append(passage.head)
            door = self._door(passage.door)
            waypoints += [
                Waypoint(passage.before[0], passage.before[1], "door_before", passage.door),
                Waypoint(door.centre[0], door.centre[1], "door", passage.door),
                Waypoint(passage.after[0], passage.after[1], "door_after", passage.door),
                Waypoint(*self.map.interior(passage.head), "room", passage.head),
            ]
        hazards = tuple(r for r in dict.fromkeys(rooms) if r in self.conditions.hazards)
        if hazards and not notes:
            notes = ("the route starts or ends in a construction zone: " + ", ".join(map(self._label, hazards)),)
        length = sum(math.dist((a.x, a.y), (b.x, b.y)) for a, b in zip(waypoints, waypoints[1:]))
        return RoomRoute(
            rooms=tuple(rooms),
            room_labels=tuple(self._label(r) for r in rooms),
            doors=tuple(doors),
            door_labels=tuple(self._door(d).label for d in doors),
            waypoints=tuple(waypoints),
            total_weight=sum(breakdown.values()),
            weights=breakdown,
            hazards_touched=hazards,
            notes=notes,
            length_m=length,
        )

    def _why_no_route(self, start: str, goal: str) -> str:
        a, b = self._label(start), self._label(goal)
        graph = self.map.graph
        anywhere, _ = shortest_b_tree(graph, start, weight=lambda e: 1.0)
        if goal not in anywhere:
            start_storey, goal_storey = graph.nodes[start]["storey"], graph.nodes[goal]["storey"]
            if start_storey != goal_storey:
                names = {s.id: s.name for s in self.map.building.storeys}
                return (f"no route from {a} to {b}: {b} is on storey {names.get(goal_storey, goal_storey)} and "
                        f"{a} on {names.get(start_storey, start_storey)}, and the robot cannot change storeys "
                        "(stairs and elevators are not driven)")
            narrow = [f"{self._door(d).label} ({why})" for d, why in self.map.impassable.items()
                      if set(self._door(d).spaces) & set(anywhere)]
            detail = f"; impassable doors on the way: {', '.join(narrow)}" if narrow else ""
            return f"no route from {a} to {b}: no passable doors join them{detail}"
        closed = self.conditions.closed_doors
        reached, _ = shortest_b_tree(graph, start, weight=lambda e: None if self.map.passages[e].door in closed else 1.0)
        cutting = sorted({
            self._door(p.door).label
            for p in self.map.passages.values()
            if p.door in closed and p.tail in reached and p.head not in reached
        })
        return f"no route from {a} to {b}: closed doors cut the way: {', '.join(cutting)}"

    def _label(self, space_id: str) -> str:
        return self.map.graph.nodes[space_id]["label"]

    def _door(self, door_id: str):
        return self.map.building.door(door_id)

    def _known_space(self, space_id: str) -> None:
        if space_id not in self.map.graph:
            raise UnknownRoomError(f"no room with id {space_id!r} in {self.map.building.name}")


def _join(legs: list[RoomRoute]) -> RoomRoute:
    first = legs[0]
    rooms, labels, doors, door_labels = list(first.rooms), list(first.room_labels), list(first.doors), list(first.door_labels)
    waypoints = list(first.waypoints)
    weights = dict(first.weights)
    notes = list(first.notes)
    for leg in legs[1:]:
        rooms += leg.rooms[1:]
        labels += leg.room_labels[1:]
        doors += leg.doors
        door_labels += leg.door_labels
        waypoints += leg.waypoints[1:]
        notes += leg.notes
        for term, value in leg.weights.items():
            weights[term] += value
    hazards = tuple(dict.fromkeys(h for leg in legs for h in leg.hazards_touched))
    return RoomRoute(tuple(rooms), tuple(labels), tuple(doors), tuple(door_labels), tuple(waypoints),
                     sum(weights.values()), weights, hazards, tuple(notes), sum(leg.length_m for leg in legs))
