"""The room planner as it was before its queries were compiled (bimnav at f8c3ece, ``RoomPlanner``): the
reference the planner's routes are compared with, field for field and to the bit.

Kept verbatim but for its name; it re-prices the map's hypergraph as the planner does, so give it a map of
its own.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from itertools import chain

from bimnav.errors import NoRouteError, UnknownRoomError
from bimnav.semantic.landmarks import Landmarks
from bimnav.semantic.passage_table import Passage
from bimnav.semantic.route import RoomRoute, StoreyChange, Waypoint
from bimnav.semantic.sbt import Bound, shortest_b_tree, shortest_b_tree_edges
from bimnav.semantic.semantic_map import SemanticMap, no_cycle_collection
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
    closed_doors: set[str] = field(default_factory=set)  # doors, and stairs, ramps and lifts out of service
    last_scanned_s: dict[str, float] = field(default_factory=dict)
    allow_handover: bool = False  # whether an operator may carry the robot where it cannot climb


@dataclass(frozen=True)
class _Step:
    """One passage as a route lists it: door, room entered, labels, its four waypoints and the
    distances along them."""

    door: str
    head: str
    door_label: str
    head_label: str
    waypoints: tuple[Waypoint, ...]
    gaps_m: tuple[float, ...]  # from the room left to each waypoint in turn
    change: StoreyChange | None = None  # a change of storeys (its step is set where a route lists it)


class ReferencePlanner:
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
        # what routes list of each passage, and its weighted terms that site state does not change
        # (distance, door, material, area) under the profile: made up front, so a query only reads them
        self._fixed: dict[int, tuple[float, ...]] = {}
        with no_cycle_collection():
            self._steps = {edge_id: self._make_step(edge_id) for edge_id in self.map.passages}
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
        """Close (or open) a door, or put a stair, ramp or lift out of service (or back), by GlobalId."""
        if door_id not in self.map.connector_passages:
            self.map.building.door(door_id)  # raises UnknownDoorError
        (self.conditions.closed_doors.add if closed else self.conditions.closed_doors.discard)(door_id)
        self._reprice([*self.map.door_passages.get(door_id, ()), *self.map.connector_passages.get(door_id, ())])

    def set_handover_allowed(self, allowed: bool = True) -> None:
        """Let an operator carry the robot over the stairs (ramps, lifts) it cannot climb, or not."""
        self.conditions.allow_handover = allowed
        self._reprice(e for ids in self.map.connector_passages.values() for e in ids)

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
            terms = self._terms(edge_id)
            finite = sum(weights[t] * v for t, v in terms.items())
            self._finite[edge_id] = finite
            self._fixed[edge_id] = tuple(weights[t] * terms[t] for t in TERMS[:4])
            passage = self.map.passages[edge_id]
            blocked = (self._shut(passage) or passage.head in self.conditions.hazards)
            graph.set_weight(edge_id, math.inf if blocked else finite)

    def _shut(self, passage: Passage) -> bool:
        """A passage closed whatever the weights: its door closed (its connection out of service), or a
        hand-over when hand-overs are not allowed."""
        return passage.door in self.conditions.closed_doors or (
            passage.connector == "handover" and not self.conditions.allow_handover)

    def _set_time(self, now_s: float) -> None:
        """Scan ages grow with time: re-price the passages into every scanned room."""
        self._now_s = now_s
        graph = self.map.graph
        self._reprice(e for room in self.conditions.last_scanned_s for e in graph.in_edges(room))

    # -- search ---------------------------------------------------------------------------------------
    def _leg(self, start: str, goal: str, *, count_start: bool = True) -> RoomRoute:
        if start == goal:
            return self._route_of(start, [], notes=(), count_start=count_start)
        bound = self._bound(goal, start)
        edges = shortest_b_tree_edges(self.map.graph, start, goal, bound=bound)
        notes: list[str] = []
        if edges is None:
            edges = shortest_b_tree_edges(
                self.map.graph, start, goal, bound=bound,
                weight=lambda e: None if self._shut(self.map.passages[e]) else self._finite[e],
            )
            if edges is None:
                raise NoRouteError(self._why_no_route(start, goal))
            crossed = [self._label(r) for r in self._hazards_on(edges, start)]
            if crossed:
                notes.append("no route avoids the construction zones: this one enters " + ", ".join(crossed))
        return self._route_of(start, edges, notes=tuple(notes), count_start=count_start)

    def _bound(self, goal: str, start: str) -> Bound | None:
        """A consistent lower bound on the weight still to go, to steer SBT towards the goal (A*).

        Landmark bounds (ALT) on the weights without site state — which only ever adds cost —
        computed once per profile; on maps with multi-tail hyperedges, no bound at all.
        """
        if self.map.graph.has_multi_tail_edges():
            return None
        if self._landmarks is None:
            weights = self.profile.as_dict()
            base = {e: sum(weights[t] * v for t, v in self._terms(e, static_only=True).items())
                    for e in self.map.passages}
            self._landmarks = Landmarks(self.map.graph, base.__getitem__)
        return self._landmarks.bound(goal, start)

    def _hazards_on(self, edges: list[int], start: str) -> list[str]:
        rooms = [start] + [self.map.passages[e].head for e in edges]
        return [r for r in rooms if r in self.conditions.hazards]

    def _route_of(self, start: str, edges: list[int], *, notes: tuple[str, ...], count_start: bool) -> RoomRoute:
        weights = self.profile.as_dict()
        totals = dict.fromkeys(TERMS, 0.0)
        if count_start:  # Eq. 2 sums the weight of every room on the path, the first included
            for term, value in self._room_terms(start, self.map.graph.nodes[start]).items():
                totals[term] += weights[term] * value
        steps = [self._steps[e] for e in edges]
        changes = tuple(replace(step.change, step=i) for i, step in enumerate(steps) if step.change is not None)
        heads = [step.head for step in steps]
        rooms = [start, *heads]
        # Each term is summed edge after edge from the start room's share (sum() adds left to right).
        # A room never scanned, or not flagged, adds exactly 0.0 to its term: only the others are priced.
        fixed = list(zip(*(self._fixed[e] for e in edges))) or [()] * 4
        scanned, flagged, now = self.conditions.last_scanned_s, self.conditions.hazards, self._now_s
        dynamic = (
            [weights["scan_age"] * scan_age_term(now - scanned[h], self.scan_half_life_s) for h in heads if h in scanned],
            [weights["hazard"] * hazard_term(True) for h in heads if h in flagged],
        )
        totals = {term: sum(values, totals[term]) for term, values in zip(TERMS, (*fixed, *dynamic))}
        # passages have one tail: the route is a chain, each step leaving the room the last one entered
        waypoints = [Waypoint(*self.map.interior(start), "room", start), *chain.from_iterable(s.waypoints for s in steps)]
        gaps = list(chain.from_iterable(step.gaps_m for step in steps))
        hazards = tuple(r for r in dict.fromkeys(rooms) if r in flagged)
        if hazards and not notes:
            notes = ("the route starts or ends in a construction zone: " + ", ".join(map(self._label, hazards)),)
        return RoomRoute(
            rooms=tuple(rooms),
            room_labels=(self._label(start), *(step.head_label for step in steps)),
            doors=tuple(step.door for step in steps),
            door_labels=tuple(step.door_label for step in steps),
            waypoints=tuple(waypoints),
            total_weight=sum(totals.values()),
            weights=totals,
            hazards_touched=hazards,
            notes=notes,
            length_m=sum(gaps),
            storey_changes=changes,
        )

    def _make_step(self, edge_id: int) -> _Step:
        passage = self.map.passages[edge_id]
        if passage.connector:
            return self._connector_step(passage)
        door = self._door(passage.door)
        points = (
            Waypoint(passage.before[0], passage.before[1], "door_before", passage.door),
            Waypoint(door.centre[0], door.centre[1], "door", passage.door),
            Waypoint(passage.after[0], passage.after[1], "door_after", passage.door),
            Waypoint(*self.map.interior(passage.head), "room", passage.head),
        )
        xy = [self.map.interior(passage.tail), passage.before, door.centre, passage.after, self.map.interior(passage.head)]
        gaps = (math.dist(xy[0], xy[1]), math.dist(xy[1], xy[2]), math.dist(xy[2], xy[3]), math.dist(xy[3], xy[4]))
        return _Step(passage.door, passage.head, door.label, self._label(passage.head), points, gaps)

    def _connector_step(self, passage: Passage) -> _Step:
        """Going up or down: to the connection's landing, over to its landing on the other storey, into
        the room there."""
        connection = self.map.building.connection(passage.door)
        tail, head = self.map.graph.nodes[passage.tail], self.map.graph.nodes[passage.head]
        label = f"{connection.label} ({passage.connector})"
        points = (
            Waypoint(passage.before[0], passage.before[1], "connector_start", passage.door),
            Waypoint(passage.after[0], passage.after[1], "connector_end", passage.door),
            Waypoint(head["interior"][0], head["interior"][1], "room", passage.head),
        )
        rise = passage.travel_m - math.dist(tail["interior"], passage.before) - math.dist(passage.after, head["interior"])
        gaps = (math.dist(tail["interior"], passage.before), rise, math.dist(passage.after, head["interior"]))
        names = {s.id: s.name for s in self.map.building.storeys}
        change = StoreyChange(0, passage.door, passage.connector, connection.label, tail["storey"], head["storey"],
                              passage.before, passage.after, names.get(tail["storey"], ""), names.get(head["storey"], ""))
        return _Step(passage.door, passage.head, label, self._label(passage.head), points, gaps, change)

    def _why_no_route(self, start: str, goal: str) -> str:
        a, b = self._label(start), self._label(goal)
        graph = self.map.graph
        passages = self.map.passages
        carried = self.conditions.allow_handover
        anywhere, _ = shortest_b_tree(
            graph, start, weight=lambda e: None if passages[e].connector == "handover" and not carried else 1.0)
        start_storey, goal_storey = graph.nodes[start]["storey"], graph.nodes[goal]["storey"]
        if goal not in anywhere and start_storey == goal_storey:
            narrow = [f"{self._door(d).label} ({why})" for d, why in self.map.impassable.items()
                      if set(self._door(d).spaces) & set(anywhere)]
            detail = f"; impassable doors on the way: {', '.join(narrow)}" if narrow else ""
            return f"no route from {a} to {b}: no passable doors join them{detail}"
        closed = self.conditions.closed_doors
        reached, _ = shortest_b_tree(graph, start, weight=lambda e: None if self._shut(passages[e]) else 1.0)
        cutting = sorted({
            self._passage_label(p) for p in passages.values()
            if p.door in closed and p.tail in reached and p.head not in reached
        })
        if start_storey != goal_storey:
            return self._why_not_there(a, b, start_storey, goal_storey, reached, cutting)
        return f"no route from {a} to {b}: closed doors cut the way: {', '.join(cutting)}"

    def _why_not_there(self, a: str, b: str, start_storey: str, goal_storey: str, reached, cutting: list[str]) -> str:
        """The robot cannot reach the goal's storey: what is closed or out of service on the way, which stairs
        (ramps, lifts) it cannot take by itself, and what would let it."""
        names = {s.id: s.name for s in self.map.building.storeys}
        where = (f"no route from {a} to {b}: {b} is on {names.get(goal_storey, goal_storey)}, {a} on "
                 f"{names.get(start_storey, start_storey)}")
        closed = self.conditions.closed_doors
        blocking = sorted({p.door for p in self.map.passages.values() if p.connector == "handover"
                           and p.door not in closed and p.tail in reached and p.head not in reached})
        parts = [f"closed or out of service on the way: {', '.join(cutting)}"] if cutting else []
        if blocking:
            building = self.map.building
            connections = [building.connection(c) for c in blocking]
            kinds = sorted({c.kind for c in connections})
            what = " and ".join({"stair": "stairs", "lift": "lifts", "ramp": "ramps"}[k] for k in kinds)
            listed = ", ".join(c.label for c in connections[:2]) + (
                f" (+{len(connections) - 2} more)" if len(connections) > 2 else "")
            reasons = "; ".join(dict.fromkeys(self.map.unclimbable[c.id] for c in connections))
            profile = ("--robot-profile legged (it climbs stairs)" if "stair" in kinds
                       else f"a robot profile that climbs {what}")
            parts.append(f"the only {'other ' if cutting else ''}ways there are {what}: {listed}; {reasons}: "
                         f"{profile} or --allow-handover (an operator carries it) would allow it")
        if not parts:
            parts.append("no stair, ramp or lift the robot can reach joins them")
        return f"{where}, and " + "; ".join(parts)

    def _passage_label(self, passage: Passage) -> str:
        if passage.connector:
            return self.map.building.connection(passage.door).label
        return self._door(passage.door).label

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
    changes, offset = [], 0
    for leg in legs:
        changes += [replace(c, step=c.step + offset) for c in leg.storey_changes]
        offset += len(leg.doors)
    return RoomRoute(tuple(rooms), tuple(labels), tuple(doors), tuple(door_labels), tuple(waypoints),
                     sum(weights.values()), weights, hazards, tuple(notes), sum(leg.length_m for leg in legs),
                     tuple(changes))
