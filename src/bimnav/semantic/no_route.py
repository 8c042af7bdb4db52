"""Why there is no room route: what cuts the way, in words an operator can act on (the message of the
planner's :class:`bimnav.errors.NoRouteError`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from bimnav.semantic.passage_table import Passage
from bimnav.semantic.sbt import shortest_b_tree
from bimnav.semantic.semantic_map import SemanticMap

if TYPE_CHECKING:
    from bimnav.semantic.planner import SiteConditions


def shut(passage: Passage, conditions: SiteConditions) -> bool:
    """A passage closed whatever the weights: its door closed (its connection out of service), or a
    hand-over when hand-overs are not allowed."""
    return passage.door in conditions.closed_doors or (
        passage.connector == "handover" and not conditions.allow_handover)


def why_no_route(semantic_map: SemanticMap, conditions: SiteConditions, start: str, goal: str) -> str:
    """What keeps the robot from ``goal`` (a space id) when it starts in ``start``: no passable door at all
    (and the doors too narrow on the way), the closed doors that cut the way, or the storey it cannot reach."""
    a, b = _label(semantic_map, start), _label(semantic_map, goal)
    graph = semantic_map.graph
    passages = semantic_map.passages
    building = semantic_map.building
    carried = conditions.allow_handover
    anywhere, _ = shortest_b_tree(
        graph, start, weight=lambda e: None if passages[e].connector == "handover" and not carried else 1.0)
    start_storey, goal_storey = graph.nodes[start]["storey"], graph.nodes[goal]["storey"]
    if goal not in anywhere and start_storey == goal_storey:
        narrow = [f"{building.door(d).label} ({why})" for d, why in semantic_map.impassable.items()
                  if set(building.door(d).spaces) & set(anywhere)]
        detail = f"; impassable doors on the way: {', '.join(narrow)}" if narrow else ""
        return f"no route from {a} to {b}: no passable doors join them{detail}"
    closed = conditions.closed_doors
    reached, _ = shortest_b_tree(graph, start, weight=lambda e: None if shut(passages[e], conditions) else 1.0)
    cutting = sorted({
        _passage_label(semantic_map, p) for p in passages.values()
        if p.door in closed and p.tail in reached and p.head not in reached
    })
    if start_storey != goal_storey:
        return _why_not_there(semantic_map, conditions, (a, b), (start_storey, goal_storey), reached, cutting)
    return f"no route from {a} to {b}: closed doors cut the way: {', '.join(cutting)}"


def _why_not_there(semantic_map: SemanticMap, conditions: SiteConditions, labels: tuple[str, str],
                   storeys: tuple[str, str], reached, cutting: list[str]) -> str:
    """The robot cannot reach the goal's storey: what is closed or out of service on the way, which stairs
    (ramps, lifts) it cannot take by itself, and what would let it."""
    (a, b), (start_storey, goal_storey) = labels, storeys
    building = semantic_map.building
    names = {s.id: s.name for s in building.storeys}
    where = (f"no route from {a} to {b}: {b} is on {names.get(goal_storey, goal_storey)}, {a} on "
             f"{names.get(start_storey, start_storey)}")
    closed = conditions.closed_doors
    blocking = sorted({p.door for p in semantic_map.passages.values() if p.connector == "handover"
                       and p.door not in closed and p.tail in reached and p.head not in reached})
    parts = [f"closed or out of service on the way: {', '.join(cutting)}"] if cutting else []
    if blocking:
        connections = [building.connection(c) for c in blocking]
        kinds = sorted({c.kind for c in connections})
        what = " and ".join({"stair": "stairs", "lift": "lifts", "ramp": "ramps"}[k] for k in kinds)
        listed = ", ".join(c.label for c in connections[:2]) + (
            f" (+{len(connections) - 2} more)" if len(connections) > 2 else "")
        reasons = "; ".join(dict.fromkeys(semantic_map.unclimbable[c.id] for c in connections))
        profile = ("--robot-profile legged (it climbs stairs)" if "stair" in kinds
                   else f"a robot profile that climbs {what}")
        parts.append(f"the only {'other ' if cutting else ''}ways there are {what}: {listed}; {reasons}: "
                     f"{profile} or --allow-handover (an operator carries it) would allow it")
    if not parts:
        parts.append("no stair, ramp or lift the robot can reach joins them")
    return f"{where}, and " + "; ".join(parts)


def _passage_label(semantic_map: SemanticMap, passage: Passage) -> str:
    if passage.connector:
        return semantic_map.building.connection(passage.door).label
    return semantic_map.building.door(passage.door).label


def _label(semantic_map: SemanticMap, space_id: str) -> str:
    return semantic_map.graph.nodes[space_id]["label"]
