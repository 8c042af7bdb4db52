"""Frozen dataclasses describing a building as a robot needs it.

Coordinates are world metres in the model's own frame, projected to the plane of each storey
(``x``, ``y``); heights are absolute metres (``z``) in the same frame. Keys are IFC GlobalIds.
"""

from __future__ import annotations

import difflib
import enum
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

from shapely.geometry import Polygon
from shapely.ops import polylabel

from bimnav.building.labels import door_labels, fold, space_labels
from bimnav.building.scenario import Scenario
from bimnav.building.schedule import Schedule
from bimnav.errors import UnknownDoorError, UnknownRoomError
from bimnav.geometry.polygons import Footprint, WallHole


class LinkSource(enum.StrEnum):
    """How the spaces a door joins were found."""

    SPACE_BOUNDARY = "space_boundary"  # the model's own IfcRelSpaceBoundary
    GEOMETRY = "geometry"  # probing both sides of the door against space footprints
    OPEN_PLAN = "open_plan"  # no door: the spaces touch along a stretch no wall stands on (building.passages)
    VIRTUAL_BOUNDARY = "virtual_boundary"  # an open-plan opening along the model's room separation lines
    WALL_OPENING = "wall_opening"  # no door: a hole in a wall that nothing fills, a doorway (building.passages)
    NONE = "none"  # no space found on either side


class WallKind(enum.StrEnum):
    WALL = "wall"
    CURTAIN_PANEL = "curtain_panel"  # an IfcPlate of an IfcCurtainWall
    CURTAIN_MULLION = "curtain_mullion"  # an IfcMember of an IfcCurtainWall
    RAILING = "railing"  # an IfcRailing (Building.railings, not among its walls)


@dataclass(frozen=True)
class Storey:
    """A building storey; ``elevation_m`` is the height of its floor."""

    id: str
    name: str
    elevation_m: float


@dataclass(frozen=True)
class Space:
    """A room, corridor or open area (an IfcSpace).

    ``name`` is IFC's Name (often a room number), ``long_name`` its LongName (often the
    room's name); ``wall_materials`` are the materials of the walls along its boundary,
    ``glazed_fraction`` the share (0–1) of its boundary length that runs along glass. A ``derived``
    space is no IfcSpace of the model: bimnav found it from the walls and doors (see
    :mod:`bimnav.building.derived_rooms`).
    """

    id: str
    name: str
    long_name: str
    storey: str | None
    footprint: Footprint
    wall_materials: tuple[str, ...] = ()
    glazed_fraction: float = 0.0
    properties: Mapping[str, Any] = field(default_factory=dict, compare=False)
    derived: bool = False

    @property
    def label(self) -> str:
        """What to call the room in front of a person, told apart from every other room.

        In a :class:`Building` the building decides it over all its spaces (:func:`space_labels`);
        a space on its own is called by its LongName, else its Name, else its id.
        """
        return self.__dict__.get("_label") or self.long_name or self.name or self.id

    def labelled(self, label: str) -> Space:
        """A copy of this space called ``label`` (what :class:`Building` does with its spaces)."""
        return _labelled(self, label)

    @property
    def area_m2(self) -> float:
        return float(self.footprint.area)

    @property
    def centroid(self) -> tuple[float, float]:
        c = self.footprint.centroid
        return (float(c.x), float(c.y))

    @cached_property
    def interior_point(self) -> tuple[float, float]:
        """A point well inside the room, for a robot to drive through.

        The centroid when it lies comfortably inside; otherwise (an L-shaped corridor, a ring
        around a core) the pole of inaccessibility, the point farthest from the walls.
        """
        largest = max(getattr(self.footprint, "geoms", [self.footprint]), key=lambda p: p.area)
        pole = polylabel(largest, tolerance=0.05)
        centroid = largest.centroid
        clearance = largest.boundary.distance(pole)
        if largest.contains(centroid) and largest.boundary.distance(centroid) >= 0.5 * clearance:
            return (float(centroid.x), float(centroid.y))
        return (float(pole.x), float(pole.y))


@dataclass(frozen=True)
class Door:
    """A door (an IfcDoor) and the spaces it joins.

    ``normal`` is the unit vector of the door's local +Y axis in plan: by IFC convention the
    side its panels swing to. ``swing_space`` is the joined space on that side, when known.
    ``operation`` is IFC's operation type (SINGLE_SWING_LEFT, SLIDING_TO_LEFT, …), taken from
    the door, else from its IfcDoorType (IFC4) or IfcDoorStyle (IFC2X3). A ``one_way`` door may
    only be passed in the direction its panels swing: from the other space into ``swing_space``.
    """

    id: str
    name: str
    storey: str | None
    centre: tuple[float, float]
    width_m: float
    height_m: float
    normal: tuple[float, float]
    operation: str
    spaces: tuple[str, ...]
    link_source: LinkSource
    swing_space: str | None = None
    one_way: bool = False
    host_wall: str | None = None
    wall_thickness_m: float = 0.2  # of the host wall across the door
    footprint: Footprint = field(default_factory=Polygon, compare=False)
    tag: str = ""  # IFC's Tag: often the authoring tool's element number

    @property
    def cuts_wall(self) -> bool:
        """Whether the passage is a cut in a wall (a door, a doorway without one) that a grid opens;
        an open-plan opening has no wall to cut."""
        return self.link_source not in (LinkSource.OPEN_PLAN, LinkSource.VIRTUAL_BOUNDARY)

    @property
    def label(self) -> str:
        """What to call the door in front of a person: its Name (else Tag) and the rooms it joins.

        In a :class:`Building` the building decides it (:func:`door_labels`); a door on its own
        is called by its Name, else its Tag, else its id.
        """
        return self.__dict__.get("_label") or self.name or self.tag or self.id

    def labelled(self, label: str) -> Door:
        """A copy of this door called ``label``."""
        return _labelled(self, label)


@dataclass(frozen=True)
class Wall:
    """A wall, or one part of a curtain wall (a panel or a mullion), as a prism.

    The footprint ignores openings: door openings are carved by whoever rasterizes walls,
    because whether a door is open is site state, not geometry.
    """

    id: str
    name: str
    storey: str | None
    footprint: Footprint
    z_min_m: float
    z_max_m: float
    materials: tuple[str, ...]
    is_glass: bool
    kind: WallKind = WallKind.WALL
    parent: str | None = None  # the IfcCurtainWall a panel or mullion belongs to
    holes: tuple[WallHole, ...] = ()  # the openings cut in it that no door or window fills: a lidar sees through
    triangles: tuple[float, ...] = ()  # its body (9 floats a triangle) where no upright prism: cut at a height


@dataclass(frozen=True)
class Window:
    """A window (an IfcWindow): glass, as far as a lidar is concerned."""

    id: str
    name: str
    storey: str | None
    footprint: Footprint
    z_min_m: float
    z_max_m: float


@dataclass(frozen=True)
class Column:
    id: str
    name: str
    storey: str | None
    footprint: Footprint
    z_min_m: float
    z_max_m: float
    materials: tuple[str, ...] = ()


@dataclass(frozen=True)
class Landing:
    """Where a vertical connection opens onto one storey: the space there (None when no space of that
    storey holds it), and the point in plan where a robot stands to take it or steps off it."""

    storey: str
    space: str | None
    point: tuple[float, float]


@dataclass(frozen=True)
class VerticalConnection:
    """A stair, ramp or lift (a connector): how people, and robots that can, change storeys.

    ``storey`` is the storey the model puts it on (its foot); ``landings`` the storeys it opens onto,
    lowest first, with the space on each (:func:`bimnav.building.connectors.land` finds them). ``source``
    says where it came from: ``ifc`` (an IfcStair, IfcRamp, flight or lift), ``stairwell`` (a stack of
    stair spaces with no stair element in them) or ``site file`` (declared by the user, ``--connectors``).
    ``z_range_m`` is the heights its geometry spans, when known.
    """

    id: str
    name: str
    kind: str  # "stair", "ramp" or "lift": the words of RobotSpec.climbs
    storey: str | None
    footprint: Footprint
    landings: tuple[Landing, ...] = ()
    source: str = "ifc"
    z_range_m: tuple[float, float] | None = None

    @property
    def label(self) -> str:
        return self.name or self.id

    @property
    def storeys(self) -> tuple[str, ...]:
        return tuple(landing.storey for landing in self.landings)


@dataclass(frozen=True)
class Asset:
    """A piece of equipment located on site (a UWB beacon on it), as written back into the model."""

    id: str  # the beacon's id
    name: str
    storey: str | None
    space: str | None  # the GlobalId of the space it stands in
    position: tuple[float, float, float]
    std_m: tuple[float, float] = (0.0, 0.0)
    detections: int = 0
    detected_at: str = ""
    global_id: str = ""


@dataclass(frozen=True)
class Building:
    """Everything read from one IFC file, plus the warnings about what it lacked.

    Its spaces and doors carry labels decided over the whole building, no two alike
    (:func:`space_labels`, :func:`door_labels`): a space given to it may come back as a copy.
    """

    name: str
    schema: str
    source: str
    storeys: tuple[Storey, ...]
    spaces: tuple[Space, ...]
    doors: tuple[Door, ...]
    walls: tuple[Wall, ...]
    windows: tuple[Window, ...] = ()
    columns: tuple[Column, ...] = ()
    vertical_connections: tuple[VerticalConnection, ...] = ()
    assets: tuple[Asset, ...] = ()
    warnings: tuple[str, ...] = ()
    scenario: Scenario | None = None  # what comes with the model for the twin and the operator
    # ways between spaces that are not doors (open plan, room separation lines): see building.passages
    openings: tuple[Door, ...] = ()
    schedule: Schedule | None = None  # the construction schedule: its tasks and the elements each builds
    railings: tuple[Wall, ...] = ()  # the IfcRailings, as walls of the kind RAILING: what a lidar meets

    def __post_init__(self) -> None:
        # a label must tell a room from every other room of the building, so the building decides
        # it, once, over all of them; each space, door and opening then carries its own
        rooms = space_labels(self.spaces, self.storeys)
        spaces = tuple(s if s.label == label else s.labelled(label) for s, label in zip(self.spaces, rooms))
        passages = self.doors + self.openings
        labelled = [d if d.label == label else d.labelled(label)
                    for d, label in zip(passages, door_labels(passages, {s.id: s.label for s in spaces}))]
        object.__setattr__(self, "spaces", spaces)
        object.__setattr__(self, "doors", tuple(labelled[:len(self.doors)]))
        object.__setattr__(self, "openings", tuple(labelled[len(self.doors):]))

    @property
    def passages(self) -> tuple[Door, ...]:
        """Every way from one space into another: the doors, then the openings."""
        return self.doors + self.openings

    def space(self, key: str) -> Space:
        """The space whose GlobalId, label, Name or LongName is ``key`` (all but the id case-insensitive).

        Raises :class:`UnknownRoomError` naming the key, with the closest names or labels when
        none matches, and the candidates' labels, storeys and ids when several do.
        """
        index = self._index
        if key in index.spaces_by_id:
            return index.spaces_by_id[key]
        folded = fold(key)
        if folded in index.spaces_by_label:
            return index.spaces_by_label[folded]
        matches = index.spaces_by_name.get(folded, [])
        if len(matches) == 1:
            return matches[0]
        where = self.name or "this building"
        if not matches:
            # what the key resembles, as the model or the page writes it
            known = {name: next(n for s in found for n in (s.name, s.long_name) if fold(n) == name)
                     for name, found in index.spaces_by_name.items()}
            known |= {label: s.label for label, s in index.spaces_by_label.items()}
            close = difflib.get_close_matches(folded, list(known), n=3, cutoff=0.6)
            hint = f"; did you mean {' or '.join(dict.fromkeys(repr(known[c]) for c in close))}?" if close else ""
            raise UnknownRoomError(f"no room called {key!r} in {where}{hint}")
        storeys = {s.id: s.name for s in self.storeys}
        options = "".join(f"\n  {s.label!r} on {storeys.get(s.storey or '', '?')} (id {s.id}, Name {s.name!r})"
                          for s in matches)  # every one, a line each, however many
        raise UnknownRoomError(f"{len(matches)} rooms are called {key!r} in {where}; "
                               f"give the id or Name of one, or its label:{options}")

    def door(self, key: str) -> Door:
        """The door (or opening) whose GlobalId, label (case-insensitive) or Name is ``key``."""
        index = self._index
        if key in index.doors_by_id:
            return index.doors_by_id[key]
        if fold(key) in index.doors_by_label:
            return index.doors_by_label[fold(key)]
        named = [d for d in self.passages if d.name == key]
        if len(named) == 1:
            return named[0]
        raise UnknownDoorError(f"no door called {key!r} in {self.name or 'this building'}"
                               + (f" ({len(named)} doors have that Name; give the label or GlobalId)" if named else ""))

    @cached_property
    def _index(self) -> _Index:
        by_name: dict[str, list[Space]] = {}
        for space in self.spaces:
            for name in {fold(space.name), fold(space.long_name)} - {""}:
                by_name.setdefault(name, []).append(space)
        return _Index(spaces_by_id={s.id: s for s in self.spaces}, spaces_by_name=by_name,
                      spaces_by_label={fold(s.label): s for s in self.spaces},
                      doors_by_id={d.id: d for d in self.passages},
                      doors_by_label={fold(d.label): d for d in self.passages})

    def storey(self, key: str) -> Storey:
        for storey in self.storeys:
            if key in (storey.id, storey.name):
                return storey
        raise UnknownRoomError(f"no storey called {key!r} in {self.name or 'this building'}")

    def connection(self, key: str) -> VerticalConnection:
        """The vertical connection (stair, ramp, lift) whose GlobalId or Name is ``key``."""
        for found in self.vertical_connections:
            if key in (found.id, found.name):
                return found
        known = ", ".join(repr(v.label) for v in self.vertical_connections[:8]) or "none"
        raise UnknownDoorError(f"no stair, ramp or lift called {key!r} in {self.name or 'this building'} "
                               f"(it has: {known})")

    def spaces_on(self, storey_id: str | None) -> Iterator[Space]:
        return (s for s in self.spaces if s.storey == storey_id)

    def doors_of(self, space_id: str) -> Iterator[Door]:
        return (d for d in self.doors if space_id in d.spaces)

    @property
    def glass_walls(self) -> tuple[Wall, ...]:
        return tuple(w for w in self.walls if w.is_glass)


@dataclass(frozen=True)
class _Index:
    spaces_by_id: dict[str, Space]
    spaces_by_name: dict[str, list[Space]]  # by folded Name and LongName; several spaces may share one
    spaces_by_label: dict[str, Space]  # by folded label: one each
    doors_by_id: dict[str, Door]
    doors_by_label: dict[str, Door]


def _labelled(thing, label: str):
    # the label is not a field: a copy made with dataclasses.replace (other names) is relabelled by
    # the building it goes into, never carries a stale one
    copy = replace(thing)
    object.__setattr__(copy, "_label", label)
    return copy
