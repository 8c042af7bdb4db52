"""The room planner: Gallo's Shortest Sum B-Tree over the semantic map, priced by live site state."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from bimnav.errors import NoRouteError, UnknownRoomError
from bimnav.semantic import _route_kernel
from bimnav.semantic.landmarks import Landmarks
from bimnav.semantic.no_route import why_no_route
from bimnav.semantic.route import Deferred, RoomRoute, StoreyChange, join_legs, made_route
from bimnav.semantic.route_steps import RouteSteps
from bimnav.semantic.sbt import Bound, shortest_b_tree_edges
from bimnav.semantic.semantic_map import SemanticMap, no_cycle_collection
from bimnav.semantic.weights import (
    DEFAULT_PROFILE,
    SCAN_HALF_LIFE_S,
    WeightProfile,
    distance_term,
    hazard_term,
    scan_age_term,
)

_ACTIVE_LANDMARKS = 6  # the landmarks that bound a query's start best (Landmarks.bound's default)
_NO_EDGES = np.zeros(0, np.int64)


@dataclass
class SiteConditions:
    """What the site says right now: construction zones, closed doors, when rooms were last scanned."""

    hazards: set[str] = field(default_factory=set)
    closed_doors: set[str] = field(default_factory=set)  # doors, and stairs, ramps and lifts out of service
    last_scanned_s: dict[str, float] = field(default_factory=dict)
    allow_handover: bool = False  # whether an operator may carry the robot where it cannot climb


class RoomPlanner:
    """Plans room routes on a :class:`SemanticMap` and keeps its weights in step with the site.

    Changes (a hazard flagged, a door closed, a room scanned, a weight moved) re-price only the
    passages they touch; the next :meth:`route` reflects them, with no rebuild from the IFC file.

    What a query reads is made up front, as flat arrays over the passages (:meth:`SemanticMap.passage_arrays`):
    each passage's weighted terms that site state does not change (distance, door, material, area) under
    the profile, kept here with the compiled search's work arrays; what a route names and its distances
    along the waypoints, which no weight changes, in a :class:`~bimnav.semantic.route_steps.RouteSteps`. A
    query is one compiled call (:func:`bimnav.semantic._route_kernel.route_search`: the search, the walk
    back and the sums) and a :class:`RoomRoute` built from its answer, its waypoints made when first read.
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
        self._landmarks: Landmarks | None = None
        with no_cycle_collection():  # it allocates a few objects per passage and keeps them all
            steps = self._steps = RouteSteps(semantic_map)
            m = len(steps.head_ids)
            self._finite = np.zeros(m)
            self._fixed = np.zeros((m, 4))
            # the compiled query's work arrays, kept between queries
            csr = semantic_map.graph.csr()
            self._state = np.zeros((len(steps.nodes), 4))
            self._state[:, _route_kernel.STAMP] = -1.0
            pushes = m + int(np.diff(csr.in_ptr).max(initial=0)) + 1
            self._heap_keys, self._heap_ranks = np.empty(pushes), np.empty(pushes, np.int64)
            self._counter = np.zeros(1, np.int64)
            self._query: tuple | None = None
            self._weights: dict[str, float] = {}
            self._start_share = np.zeros((0, 2))
            self.set_profile(profile)

    # -- live changes ---------------------------------------------------------------------------
    def set_profile(self, profile: WeightProfile) -> None:
        self.profile = profile
        self._landmarks = None  # their bounds hold for one profile's weights
        self._query = None
        w = self._weights = profile.as_dict()
        steps = self._steps
        a = steps.arrays
        self._fixed = np.ascontiguousarray(np.column_stack((
            w["distance"] * (a.travel_m / self.map.typical_travel_m), w["door"] * a.door_cost,
            w["material"] * steps.material[a.head], w["area"] * steps.area[a.head]))).reshape(len(a.head), 4)
        self._start_share = np.ascontiguousarray(
            np.column_stack((w["material"] * steps.material, w["area"] * steps.area))).reshape(len(steps.nodes), 2)
        self._reprice(None)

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
        space = self.map.building.space
        if not via:
            a, b = space(start).id, space(goal).id
            self._set_time(now_s)
            return self._leg(a, b)
        stops = [space(key).id for key in (start, *via, goal)]
        self._set_time(now_s)
        # A via room ends one leg and starts the next: count its own weight once.
        legs = [self._leg(a, b, count_start=i == 0) for i, (a, b) in enumerate(zip(stops, stops[1:]))]
        return join_legs(legs) if len(legs) > 1 else legs[0]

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
            self._reprice(None)
        return outbound, back

    def passage_weight(self, edge_id: int) -> float:
        """The weight a passage has now (hazards and closed doors included, as inf)."""
        return self.map.graph.weight(edge_id)

    # -- pricing ------------------------------------------------------------------------------------
    def _terms(self, edge_id: int, *, static_only: bool = False) -> dict[str, float]:
        """One passage's terms, unweighted (what the arrays hold, weighted, for every passage)."""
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

    def _reprice(self, edge_ids: Iterable[int] | None) -> None:
        """Re-price ``edge_ids`` (None: every passage) from the fixed terms and the site state of the moment:
        each term weighted and summed in :data:`TERMS` order, as one passage's ``sum()`` of them would."""
        if edge_ids is None:
            ids = np.arange(len(self._finite))
        else:
            ids = np.fromiter(edge_ids, np.int64)
            if not len(ids):
                return
        w, index = self._weights, self._steps.node_index
        heads = self._steps.arrays.head[ids]
        conditions = self.conditions
        scan = np.zeros(len(ids))
        hazard = np.zeros(len(ids))
        if conditions.last_scanned_s:
            node_scan = {index[r]: scan_age_term(self._now_s - t, self.scan_half_life_s)
                         for r, t in conditions.last_scanned_s.items() if r in index}
            scan = np.array([node_scan.get(h, 0.0) for h in heads.tolist()])
        flagged = np.zeros(len(heads), bool)
        if conditions.hazards:
            rows = np.array([index[r] for r in conditions.hazards if r in index], np.int64)
            flagged = np.isin(heads, rows)
            hazard = flagged.astype(float)
        f = self._fixed[ids]
        finite = ((((f[:, 0] + f[:, 1]) + f[:, 2]) + f[:, 3]) + w["scan_age"] * scan) + w["hazard"] * hazard
        self._finite[ids] = finite
        blocked = self._shut_mask(ids) | flagged
        self.map.graph.set_weights(ids, np.where(blocked, math.inf, finite))

    def _shut_mask(self, ids: np.ndarray | None = None) -> np.ndarray:
        """Which passages are closed whatever the weights (:func:`bimnav.semantic.no_route.shut`), as a mask over
        ``ids`` (None: all)."""
        steps = self._steps
        doors = steps.arrays.door if ids is None else steps.arrays.door[ids]
        handover = steps.handover if ids is None else steps.handover[ids]
        shut = np.zeros(len(doors), bool) if self.conditions.allow_handover else handover.copy()
        if self.conditions.closed_doors:
            closed = np.zeros(len(steps.arrays.door_keys), bool)
            closed[[steps.door_index[d] for d in self.conditions.closed_doors if d in steps.door_index]] = True
            shut = shut | closed[doors]
        return shut

    def _set_time(self, now_s: float) -> None:
        """Scan ages grow with time: re-price the passages into every scanned room."""
        self._now_s = now_s
        if self.conditions.last_scanned_s:
            graph = self.map.graph
            self._reprice(e for room in self.conditions.last_scanned_s for e in graph.in_edges(room))

    # -- search ---------------------------------------------------------------------------------------
    def _leg(self, start: str, goal: str, *, count_start: bool = True) -> RoomRoute:
        if start == goal:
            return self._route_of(start, _NO_EDGES, (*self._start_fixed(start, count_start).tolist(), 0.0), notes=(),
                                  count_start=count_start)
        query = self._query
        if query is None or query[0] is not self.map.graph._csr:
            query = self._prepare_query(goal, start)
        if query is not None:
            index = self._steps.node_index
            found = _route_kernel.route_search(  # type: ignore[call-arg]
                *query[1], index[start], index[goal], *query[2], count_start)
            if found[5] == found[5]:  # a NaN length: not reached
                return self._route_of(start, found[0], found[1:], notes=(), count_start=count_start)
        bound = self._bound(goal, start)
        notes: list[str] = []
        edges = shortest_b_tree_edges(self.map.graph, start, goal, bound=bound)
        if edges is None:
            edges = shortest_b_tree_edges(self.map.graph, start, goal, bound=bound,
                                          weight=np.where(self._shut_mask(), math.inf, self._finite))
            if edges is None:
                raise NoRouteError(why_no_route(self.map, self.conditions, start, goal))
            crossed = [self._label(r) for r in self._hazards_on(edges, start)]
            if crossed:
                notes.append("no route avoids the construction zones: this one enters " + ", ".join(crossed))
        chain_ = np.array(edges, np.int64)
        sums = _route_kernel.route_sums(chain_, self._fixed, self._steps.gaps, self._steps.gap_count,
                                        *self._start_fixed(start, count_start).tolist())
        return self._route_of(start, chain_, sums, notes=tuple(notes), count_start=count_start)

    def _prepare_query(self, goal: str, start: str) -> tuple | None:
        """The compiled query's arguments but the start, the goal and ``count_start``, kept until the
        hypergraph's CSR arrays or the profile change; None on maps with multi-tail hyperedges (the general
        search then decides)."""
        graph = self.map.graph
        if graph.has_multi_tail_edges():
            return None
        if self._landmarks is None:
            self._bound(goal, start)
        landmarks = self._landmarks
        assert landmarks is not None
        csr = graph.csr()
        out_ptr, out_edges = csr.live_out()
        self._query = (csr, (out_ptr, out_edges, csr.in_ptr, csr.in_edges, csr.first_tail, csr.head, csr.weight,
                             landmarks.vectors, landmarks.k, _ACTIVE_LANDMARKS),
                       (self._state, self._heap_keys, self._heap_ranks, self._counter,
                        self._fixed, self._steps.gaps, self._steps.gap_count, self._start_share))
        return self._query

    def _bound(self, goal: str, start: str) -> Bound | None:
        """A consistent lower bound on the weight still to go, to steer SBT towards the goal (A*).

        Landmark bounds (ALT) on the weights without site state — which only ever adds cost —
        computed once per profile; on maps with multi-tail hyperedges, no bound at all.
        """
        if self.map.graph.has_multi_tail_edges():
            return None
        if self._landmarks is None:
            f = self._fixed
            self._landmarks = Landmarks(self.map.graph, ((f[:, 0] + f[:, 1]) + f[:, 2]) + f[:, 3])
        return self._landmarks.bound(goal, start, active=_ACTIVE_LANDMARKS)

    def _hazards_on(self, edges: list[int], start: str) -> list[str]:
        rooms = [start] + [self._steps.head_ids[e] for e in edges]
        return [r for r in rooms if r in self.conditions.hazards]

    def _start_fixed(self, start: str, count_start: bool) -> np.ndarray:
        """The start room's share of the fixed terms (Eq. 2 counts the first room's weight too)."""
        if not count_start:
            return np.zeros(4)
        row = self._steps.node_index[start]
        return np.array([0.0, 0.0, 0.0 + self._start_share[row, 0], 0.0 + self._start_share[row, 1]])

    def _route_of(self, start: str, edges: np.ndarray, sums, *, notes: tuple[str, ...], count_start: bool) -> RoomRoute:
        """The route along ``edges`` from ``start``, with the kernel's sums ``(distance, door, material, area,
        length)``; the site-state terms (scan age, hazards) summed here, over the few rooms they touch."""
        el = edges.tolist()
        steps = self._steps
        head_ids = steps.head_ids
        heads = [head_ids[e] for e in el]
        rooms = (start, *heads)
        conditions, w = self.conditions, self._weights
        scanned, flagged = conditions.last_scanned_s, conditions.hazards
        scan_total = hazard_total = 0.0
        if count_start:
            seen = scanned.get(start)
            scan_total += w["scan_age"] * scan_age_term(None if seen is None else self._now_s - seen, self.scan_half_life_s)
            hazard_total += w["hazard"] * hazard_term(start in flagged)
        if scanned:
            now, half_life = self._now_s, self.scan_half_life_s
            scan_total = sum([w["scan_age"] * scan_age_term(now - scanned[h], half_life) for h in heads if h in scanned],
                             scan_total)
        hazards: tuple[str, ...] = ()
        if flagged:
            hazard_total = sum([w["hazard"] * hazard_term(True) for h in heads if h in flagged], hazard_total)
            hazards = tuple(r for r in dict.fromkeys(rooms) if r in flagged)
            if hazards and not notes:
                notes = ("the route starts or ends in a construction zone: " + ", ".join(map(self._label, hazards)),)
        distance, door, material, area, length = sums
        totals = {"distance": distance, "door": door, "material": material, "area": area,
                  "scan_age": scan_total, "hazard": hazard_total}
        changes: tuple[StoreyChange, ...] = ()
        stepped = steps.changes
        if stepped and not stepped.keys().isdisjoint(el):
            changes = tuple(replace(stepped[e], step=i) for i, e in enumerate(el) if e in stepped)
        door_ids, door_labels, head_labels = steps.door_ids, steps.door_labels, steps.head_labels
        return made_route(rooms, (steps.node_label[steps.node_index[start]], *[head_labels[e] for e in el]),
                          tuple([door_ids[e] for e in el]), tuple([door_labels[e] for e in el]),
                          Deferred(partial(steps.waypoints, start, el)), sum(totals.values()), totals, hazards,
                          notes, length, changes)

    def _label(self, space_id: str) -> str:
        return self.map.graph.nodes[space_id]["label"]

    def _known_space(self, space_id: str) -> None:
        if space_id not in self.map.graph:
            raise UnknownRoomError(f"no room with id {space_id!r} in {self.map.building.name}")
