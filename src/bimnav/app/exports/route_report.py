"""A room route as text for a person at a terminal."""

from __future__ import annotations

from bimnav.app.sanitize import MAX_CHARS, shown
from bimnav.semantic import RoomRoute


def route_text(route: RoomRoute) -> str:
    """The route's rooms and doors, its weights and notes; every name as :func:`shown` prints it."""
    steps = [shown(route.room_labels[0])]
    for door, room in zip(route.door_labels, route.room_labels[1:]):
        steps += [f"[{shown(door)}]", shown(room)]
    breakdown = ", ".join(f"{term} {value:.2f}" for term, value in route.weights.items() if value)
    lines = [
        " -> ".join(steps),
        f"total weight {route.total_weight:.2f} ({breakdown or 'nothing'}); {route.length_m:.1f} m through "
        f"{len(route.waypoints)} waypoints",
    ]
    for change in route.storey_changes:
        how = (f"an operator carries the robot by {shown(change.label)}" if change.kind == "handover"
               else f"the robot takes the {change.kind} {shown(change.label)}")
        lines.append(f"storeys: from {shown(route.room_labels[change.step])} on {shown(change.from_storey_name)}, "
                     f"{how} to {shown(route.room_labels[change.step + 1])} on {shown(change.to_storey_name)}")
    if route.hazards_touched:
        lines.append("WARNING: " + "; ".join(map(_note, route.notes)))
    else:
        lines += [f"note: {_note(n)}" for n in route.notes]
    return "\n".join(lines)


def _note(note: str) -> str:  # a note names rooms: escaped as they are, with room for a few names
    return shown(note, max_chars=4 * MAX_CHARS)
