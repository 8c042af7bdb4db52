"""One reading of an IFC file: what its steps share (the file, its unit, the placements, the shapes
read) and what the model lacked, said to the user as warnings."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.unit

from bimnav.errors import UnknownRoomError
from bimnav.ifc import relations
from bimnav.ifc.doors import DoorFrame, door_frame
from bimnav.ifc.shapes import Mesh, Placements, Prism

Entities = Sequence[ifcopenshell.entity_instance]  # elements of the model, as by_type gives them
SHOWN = 5  # elements named per warning; the rest are counted


class ReadContext:
    """The state of one reading: ``prisms`` and ``meshes`` (by STEP id) once the geometry is read,
    ``problems`` (what, elements) and ``notes`` as the readers find them; ``storey``, the one storey read
    (an IfcBuildingStorey, from a name or GlobalId), or None for all; ``direct``: the bodies bimnav reads
    itself (mapped extrusions, upright profiles, the doors' vertices) are read without the kernel (False:
    only plain vertical extrusions are, the reference that reading is checked against)."""

    def __init__(self, ifc_file: ifcopenshell.file, path: Path, *, use_space_boundaries: bool,
                 derive_rooms: bool | None, progress: bool | None, storey: str | None = None,
                 direct: bool = True) -> None:
        self.file = ifc_file
        self.path = path
        self.use_sb = use_space_boundaries
        self.derive = derive_rooms
        self.progress = progress
        self.direct = direct
        self.problems: dict[str, list[str]] = defaultdict(list)
        self.notes: list[str] = []
        self.scale = self._unit_scale()
        self.placements = Placements(self.scale)
        self.prisms: dict[int, Prism] = {}
        self.meshes: dict[int, Mesh] = {}
        self.storeys = relations.StoreyIndex(ifc_file)
        self.storey = self._chosen(storey) if storey is not None else None

    def _chosen(self, key: str) -> ifcopenshell.entity_instance:
        levels = self.file.by_type("IfcBuildingStorey")
        for storey in levels:
            if key in (storey.GlobalId, storey.Name):
                return storey
        known = ", ".join(repr(s.Name or s.GlobalId) for s in levels[:8]) + (", …" if len(levels) > 8 else "")
        raise UnknownRoomError(f"no storey called {key!r} in {self.path.name} (it has: {known or 'none'})")

    def keeps(self, element: ifcopenshell.entity_instance) -> bool:
        """Whether the element is read: always, unless one storey is read and it is on another (or none)."""
        return self.storey is None or self.storeys.storey_of(element) == self.storey

    def _unit_scale(self) -> float:
        try:
            return float(ifcopenshell.util.unit.calculate_unit_scale(self.file))
        except Exception:  # a missing or malformed IfcUnitAssignment
            self.notes.append("the model's length unit cannot be read; assuming metres")
            return 1.0

    def problem(self, what: str, element: ifcopenshell.entity_instance) -> None:
        """Say that ``element`` is one of ``what`` (a group of a warning)."""
        self.problems[what].append(label(element))

    def storey_id(self, element: ifcopenshell.entity_instance) -> str | None:
        """The GlobalId of the element's storey; an element on none is said."""
        storey = self.storeys.storey_of(element)
        if storey is None:
            self.problem("not on any storey", element)
            return None
        return storey.GlobalId

    def storey_of(self, element: ifcopenshell.entity_instance) -> str | None:
        """The GlobalId of the element's storey, None when it is on none (unsaid)."""
        storey = self.storeys.storey_of(element)
        return storey.GlobalId if storey is not None else None

    def prism(self, element: ifcopenshell.entity_instance, what: str) -> Prism | None:
        """The element's prism; one without a plan is said, as one of ``what`` skipped."""
        prism = self.prisms.get(element.id())
        if prism is None or prism.footprint.is_empty:
            self.problem(f"{what} without geometry (skipped)", element)
            return None
        return prism

    def door_frame(self, door: ifcopenshell.entity_instance) -> DoorFrame:
        """A door's plan frame from its placement and mesh (metres)."""
        width = (door.OverallWidth or 0.0) * self.scale or None
        height = (door.OverallHeight or 0.0) * self.scale or None
        return door_frame(self.placements.of(door), self.meshes.get(door.id()), width, height)

    def warnings(self) -> tuple[str, ...]:
        """The notes, then one line per kind of problem naming its first elements."""
        return tuple(self.notes + [problem_line(what, names) for what, names in self.problems.items()])


def storey_of(element: ifcopenshell.entity_instance) -> str | None:
    """The GlobalId of the element's storey, None when it is on none (unsaid)."""
    storey = relations.storey_of(element)
    return storey.GlobalId if storey is not None else None


def problem_line(what: str, names: list[str]) -> str:
    """``3 doors without geometry: a, b, c`` (the first :data:`SHOWN` named, the rest counted)."""
    shown = ", ".join(names[:SHOWN]) + (f" (+{len(names) - SHOWN} more)" if len(names) > SHOWN else "")
    return f"{len(names)} {what}: {shown}"


def label(element: ifcopenshell.entity_instance) -> str:
    """How a warning names an element: its class, its name if it has one, its GlobalId."""
    name = getattr(element, "Name", None)
    return f"{element.is_a()} {name!r} ({element.GlobalId})" if name else f"{element.is_a()} {element.GlobalId}"


def unique(items: Iterable[str]) -> list[str]:
    """The items in their order, each once."""
    return list(dict.fromkeys(items))
