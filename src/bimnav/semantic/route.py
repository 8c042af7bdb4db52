"""RoomRoute: what the room planner answers."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any


class Deferred:
    """A field value given as the function that makes it: :class:`MadeOnRead` calls it on the first read."""

    __slots__ = ("make",)

    def __init__(self, make: Callable[[], Any]):
        self.make = make


class MadeOnRead:
    """A dataclass field that may be given as a :class:`Deferred`, and is then made when first read (and
    kept). Anything else is stored as given. Reads, equality, ``repr``, :func:`dataclasses.replace` and
    pickling all see the made value; a route's waypoints are made so only when someone wants them."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.slot = f"_{name}_value"

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            raise AttributeError(self.slot)  # no default: dataclasses then asks for the field in __init__
        value = obj.__dict__[self.slot]
        if type(value) is Deferred:
            value = obj.__dict__[self.slot] = value.make()
        return value

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__[self.slot] = value


@dataclass(frozen=True)
class Waypoint:
    """A point the robot drives through: a room's interior point, or before / at / after a door."""

    x: float
    y: float
    kind: str  # 'room', 'door_before', 'door', 'door_after'; 'connector_start', 'connector_end' on a change of storeys
    ref: str  # the space, door or connection GlobalId


@dataclass(frozen=True)
class StoreyChange:
    """A change of storeys on a route: after ``rooms[step]`` the robot takes ``connector`` (a stair, ramp
    or lift, the GlobalId or site id of the connection) by ``kind`` (``stair``, ``ramp``, ``lift``, or
    ``handover``: an operator carries it), from its landing ``start_xy`` on ``from_storey`` to ``end_xy``
    on ``to_storey``."""

    step: int
    connector: str
    kind: str
    label: str
    from_storey: str
    to_storey: str
    start_xy: tuple[float, float]
    end_xy: tuple[float, float]
    from_storey_name: str = ""
    to_storey_name: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"step": self.step, "connector": self.connector, "kind": self.kind, "label": self.label,
                "from_storey": self.from_storey, "to_storey": self.to_storey,
                "from_storey_name": self.from_storey_name, "to_storey_name": self.to_storey_name,
                "start": [round(c, 3) for c in self.start_xy], "end": [round(c, 3) for c in self.end_xy]}


@dataclass(frozen=True)
class RoomRoute:
    """A semantic path: rooms and the doors between them, in order, with waypoints and weights.

    ``rooms[i]`` and ``rooms[i + 1]`` are joined by ``doors[i]``. ``weights`` breaks
    ``total_weight`` down by term; ``hazards_touched`` lists the flagged rooms the route enters
    (only when no other route exists, or when the start or goal is one), with a note saying so.
    """

    rooms: tuple[str, ...]
    room_labels: tuple[str, ...]
    doors: tuple[str, ...]
    door_labels: tuple[str, ...]
    waypoints: tuple[Waypoint, ...]  # a MadeOnRead field (below)
    total_weight: float
    weights: dict[str, float]
    hazards_touched: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())
    length_m: float = 0.0
    storey_changes: tuple[StoreyChange, ...] = ()  # where it goes up or down, in order

    def __getstate__(self) -> dict[str, Any]:
        _ = self.waypoints  # made before pickling or copying: a Deferred holds its planner
        return dict(self.__dict__)

    def to_dict(self) -> dict[str, Any]:
        return {
            "rooms": [{"id": i, "label": label} for i, label in zip(self.rooms, self.room_labels)],
            "doors": [{"id": i, "label": label} for i, label in zip(self.doors, self.door_labels)],
            "waypoints": [[round(w.x, 3), round(w.y, 3)] for w in self.waypoints],
            "waypoint_kinds": [w.kind for w in self.waypoints],
            "total_weight": round(self.total_weight, 4),
            "weights": {k: round(v, 4) for k, v in self.weights.items()},
            "hazards_touched": list(self.hazards_touched),
            "length_m": round(self.length_m, 2),
            "notes": list(self.notes),
            "storey_changes": [c.to_dict() for c in self.storey_changes],
        }


def _made_on_read(cls: type, name: str) -> None:
    """Make ``cls``'s field ``name`` a :class:`MadeOnRead` one (after the dataclass is made, so that the field
    keeps no default; its ``__init__`` stores the value through the descriptor)."""
    descriptor = MadeOnRead()
    descriptor.__set_name__(cls, name)
    setattr(cls, name, descriptor)


_made_on_read(RoomRoute, "waypoints")


def made_route(rooms, room_labels, doors, door_labels, waypoints, total_weight, weights, hazards_touched, notes,
               length_m, storey_changes) -> RoomRoute:
    """``RoomRoute(...)`` in one step: the frozen dataclass's ``__init__`` sets its eleven fields one
    ``object.__setattr__`` at a time, 10 % of a query on a cold cache."""
    route = object.__new__(RoomRoute)
    route.__dict__.update(rooms=rooms, room_labels=room_labels, doors=doors, door_labels=door_labels,
                          _waypoints_value=waypoints, total_weight=total_weight, weights=weights,
                          hazards_touched=hazards_touched, notes=notes, length_m=length_m,
                          storey_changes=storey_changes)
    return route


def join_legs(legs: list[RoomRoute]) -> RoomRoute:
    """One route through ``legs`` in order, each starting where the one before ends (a via room)."""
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
