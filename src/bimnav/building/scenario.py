"""A building's scenario: what comes with a model for the twin and the operator, as plain data.

Where the robot starts, the user-study task, the test room, what stands on site that the BIM
lacks (boxes, people walking) and the UWB beacons on equipment (the equipment register: ids and
mounting heights, and in a simulation their true positions). The demo building carries its own
(:data:`bimnav.building.demo.SCENARIO`), stored in its IFC file as JSON, so any copy of the file
brings it along; other models have none unless their author adds one (:meth:`Scenario.from_json`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

from bimnav.errors import BimnavError, UnknownRoomError

TASK_LIMIT_S = 15 * 60


@dataclass(frozen=True)
class Box:
    """A box on site, not in the BIM."""

    name: str
    centre: tuple[float, float]
    size_m: tuple[float, float]
    height_m: float


@dataclass(frozen=True)
class Beacon:
    """A UWB beacon on a piece of equipment."""

    id: str
    position_m: tuple[float, float, float]


@dataclass(frozen=True)
class Walker:
    """A person walking back and forth between two points, as a disc."""

    a: tuple[float, float]
    b: tuple[float, float]
    speed_mps: float = 1.0
    radius_m: float = 0.25
    phase_m: float = 0.0

    def position(self, time_s: float) -> tuple[float, float]:
        length = math.dist(self.a, self.b)
        s = (self.phase_m + self.speed_mps * time_s) % (2 * length)
        f = s / length if s <= length else 2 - s / length
        return (self.a[0] + (self.b[0] - self.a[0]) * f, self.a[1] + (self.b[1] - self.a[1]) * f)


@dataclass(frozen=True)
class StudyTask:
    """Visit these rooms, keep out of that one, come back to the start, within the time limit."""

    visit: tuple[str, ...]
    avoid: str
    start: str
    limit_s: float = TASK_LIMIT_S

    def describe(self, label: Callable[[str], str] = str) -> str:
        """The task as a participant reads it, each room as ``label`` names it (a GlobalId is no name).

        >>> StudyTask(("B1", "B2"), "HALL", "C").describe(str.lower)
        'Visit b1, b2; do not enter hall; return to c; 15 minutes at most.'
        """
        return (f"Visit {', '.join(map(label, self.visit))}; do not enter {label(self.avoid)}; return to "
                f"{label(self.start)}; {self.limit_s / 60:.0f} minutes at most.")


@dataclass(frozen=True)
class Scenario:
    """Rooms are named as :meth:`bimnav.building.Building.space` finds them (GlobalId, Name or LongName); a
    model stores its scenario with GlobalIds, so that renaming a room keeps it, and the reader resolves
    what it reads (:meth:`resolved`), dropping what names a room the model lacks.

    >>> s = Scenario.from_json('{"name": "site", "beacons": [{"id": "A1", "position_m": [1, 2, 0.5]}]}')
    >>> s.beacon_heights_m
    {'A1': 0.5}
    >>> Scenario.from_json(s.to_json()) == s
    True
    """

    name: str
    start_room: str | None = None
    test_room: str | None = None
    study: StudyTask | None = None
    boxes: tuple[Box, ...] = ()
    walkers: tuple[Walker, ...] = ()
    beacons: tuple[Beacon, ...] = field(default=())

    def resolved(self, room_id: Callable[[str], str]) -> tuple[Scenario, list[str]]:
        """This scenario with each room it names given as ``room_id`` gives it (a GlobalId), and the notes
        of what was dropped: a room that ``room_id`` does not know (it raises :class:`UnknownRoomError`)
        drops the start or test room it was, or the whole study task it is part of.

        >>> ids = {"HALL": "0hall", "B1": "0b1"}
        >>> def room_id(name):
        ...     if name not in ids:
        ...         raise UnknownRoomError(f"no room called {name!r}")
        ...     return ids[name]
        >>> s, notes = Scenario("x", start_room="HALL", study=StudyTask(("B1", "B9"), "HALL", "HALL")).resolved(room_id)
        >>> s.start_room, s.study, notes
        ('0hall', None, ["the scenario's study task: no room called 'B9'; dropped"])
        """
        notes: list[str] = []

        def one(name: str | None, what: str) -> str | None:
            if name is None:
                return None
            try:
                return room_id(name)
            except UnknownRoomError as exc:
                notes.append(f"the scenario's {what}: {exc}; dropped")
                return None

        study = self.study
        if study is not None:
            names = (*study.visit, study.avoid, study.start)
            rooms = [room for room in (one(name, "study task") for name in names) if room is not None]
            study = StudyTask(tuple(rooms[:-2]), rooms[-2], rooms[-1], study.limit_s) if len(rooms) == len(names) else None
        return replace(self, start_room=one(self.start_room, "start room"), test_room=one(self.test_room, "test room"),
                       study=study), notes

    @property
    def beacon_heights_m(self) -> dict[str, float]:
        return {b.id: b.position_m[2] for b in self.beacons}

    def to_json(self) -> str:
        return json.dumps(asdict(self), ensure_ascii=False, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> Scenario:
        """Raises :class:`BimnavError` saying which field is wrong."""
        try:
            data = json.loads(text)
            study = data.get("study")
            return cls(
                name=str(data["name"]), start_room=data.get("start_room"), test_room=data.get("test_room"),
                study=None if study is None else StudyTask(tuple(study["visit"]), study["avoid"], study["start"],
                                                           float(study.get("limit_s", TASK_LIMIT_S))),
                boxes=tuple(Box(b["name"], _xy(b["centre"]), _xy(b["size_m"]), _number(b["height_m"]))
                            for b in data.get("boxes", ())),
                walkers=tuple(Walker(_xy(w["a"]), _xy(w["b"]), _number(w.get("speed_mps", 1.0)),
                                     _number(w.get("radius_m", 0.25)), _number(w.get("phase_m", 0.0)))
                              for w in data.get("walkers", ())),
                beacons=tuple(Beacon(str(b["id"]), _xyz(b["position_m"])) for b in data.get("beacons", ())),
            )
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise BimnavError(f"the model's scenario is not readable: {type(exc).__name__} {exc}") from None


def _number(value) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{value!r} is not a finite number")
    return number


def _xy(values) -> tuple[float, float]:
    x, y = values
    return _number(x), _number(y)


def _xyz(values) -> tuple[float, float, float]:
    x, y, z = values
    return _number(x), _number(y), _number(z)
