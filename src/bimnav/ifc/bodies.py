"""The 3-D bodies of a model's elements, for the exports that show the building in 3-D (glTF, Gazebo).

Each element's body comes from IfcOpenShell's iterator with the import's settings
(:func:`bimnav.ifc.shapes.kernel_meshes`), in the map frame of ``bimnav map``: the model's world
coordinates in metres, z up (ENU, REP 103). Spaces, openings and virtual elements have no body here:
only what stands in the building.

Each body has a role (:func:`role_of`): the building's ``structure`` (walls, slabs, columns, beams, curtain
walls and their parts, doors, windows, stairs, railings, lifts, ...), or the design model's ``contents``
(furniture, the services' terminals, runs and devices, building-element proxies, plants), which a
construction site does not have yet. The split is by IFC class, here only (:data:`CONTENTS_CLASSES`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.element
import numpy as np

from bimnav.building.materials import material_class
from bimnav.building.model import Storey
from bimnav.errors import UnknownRoomError
from bimnav.ifc import relations
from bimnav.ifc.context import storey_of
from bimnav.ifc.shapes import Placements, kernel_meshes
from bimnav.ifc.source import open_ifc

# what is no body of the building: cut from others (openings), or not there (virtual elements)
_NOT_BODIES = ("IfcFeatureElement", "IfcVirtualElement")
# the design model's contents, with their subclasses (IFC2X3 and IFC4): furniture and furnishing, every
# distribution element (air terminals, sanitary terminals, lights, pipes, ducts, fittings, devices, sensors),
# IFC2X3's electrical and equipment elements, proxies (shrubs, baths, wardrobes: what the authoring tool had
# no class for) and IFC4's geographic elements (trees); every other element is the building's structure
CONTENTS_CLASSES = ("IfcFurnishingElement", "IfcDistributionElement", "IfcElectricalElement",
                    "IfcEquipmentElement", "IfcBuildingElementProxy", "IfcGeographicElement")
STRUCTURE, CONTENTS = "structure", "contents"


@dataclass(frozen=True)
class Body:
    """An element's triangles in the map frame (metres, z up): ``verts`` N×3, ``faces`` M×3."""

    id: str  # the element's GlobalId
    ifc_class: str
    name: str
    storey: str | None  # the GlobalId of its storey, None when it is on none
    materials: tuple[str, ...]
    material_class: str  # glass, metal, concrete, masonry, gypsum, wood or other (bimnav.building.materials)
    verts: np.ndarray
    faces: np.ndarray
    role: str = STRUCTURE  # STRUCTURE or CONTENTS (:func:`role_of`)

    @property
    def is_contents(self) -> bool:
        return self.role == CONTENTS

    @property
    def is_glass(self) -> bool:
        return self.material_class == "glass"

    @property
    def is_door(self) -> bool:
        return self.ifc_class in ("IfcDoor", "IfcDoorStandardCase")


@dataclass(frozen=True)
class Bodies:
    """The model's storeys (lowest first) and the bodies of its elements, in the file's order."""

    name: str
    storeys: tuple[Storey, ...]
    bodies: tuple[Body, ...]


def read_bodies(path: str | Path, *, storey: str | None = None, openings: bool = False,
                on_shape: Callable[[], None] | None = None) -> Bodies:
    """Every element's body in the file at ``path`` (on the storey whose name or GlobalId is ``storey``
    only, when given); with ``openings`` the walls' openings (doorways, windows) are cut."""
    ifc_file = open_ifc(path)
    levels = _storeys(ifc_file)
    elements = body_elements(ifc_file)
    storey_ids = {e.id(): storey_of(e) for e in elements}
    if storey is not None:
        chosen = next((s for s in levels if storey in (s.id, s.name)), None)
        if chosen is None:
            known = ", ".join(repr(s.name) for s in levels[:8]) or "none"
            raise UnknownRoomError(f"no storey called {storey!r} in {Path(path).name} (it has: {known})")
        elements = [e for e in elements if storey_ids[e.id()] == chosen.id]
        levels = [chosen]
    meshes = kernel_meshes(ifc_file, elements, on_shape=(lambda _: on_shape()) if on_shape else None, openings=openings)
    bodies = []
    for element in elements:
        mesh = meshes.get(element.id())
        if mesh is None or len(mesh.faces) == 0:
            continue
        materials, glass = relations.materials_of(element)
        kind = "glass" if glass or _unnamed_panel(element, materials) else _material_class(materials)
        bodies.append(Body(element.GlobalId, element.is_a(), element.Name or "", storey_ids[element.id()], materials,
                           kind, mesh.verts, mesh.faces, role_of(element)))
    project = ifc_file.by_type("IfcProject")
    name = (project[0].LongName or project[0].Name or "") if project else ""
    return Bodies(name or Path(path).stem, tuple(levels), tuple(bodies))


def body_elements(ifc_file: ifcopenshell.file) -> list[ifcopenshell.entity_instance]:
    """The elements that may have a body: every IfcElement with a representation, but openings (and
    other features cut from elements) and virtual elements."""
    return [e for e in ifc_file.by_type("IfcElement")
            if not any(e.is_a(kind) for kind in _NOT_BODIES) and e.Representation is not None]


def role_of(element: ifcopenshell.entity_instance) -> str:
    """:data:`CONTENTS` for an element of one of :data:`CONTENTS_CLASSES` (or of a subclass), else
    :data:`STRUCTURE`."""
    return CONTENTS if any(element.is_a(kind) for kind in CONTENTS_CLASSES) else STRUCTURE


def _storeys(ifc_file: ifcopenshell.file) -> list[Storey]:
    placements = Placements(_unit_scale(ifc_file))
    levels = [Storey(s.GlobalId, s.Name or s.GlobalId, round(float(placements.of(s)[2, 3]), 4))
              for s in ifc_file.by_type("IfcBuildingStorey")]
    return sorted(levels, key=lambda s: s.elevation_m)


def _unit_scale(ifc_file: ifcopenshell.file) -> float:
    import ifcopenshell.util.unit

    try:
        return float(ifcopenshell.util.unit.calculate_unit_scale(ifc_file))
    except Exception:  # a missing or malformed IfcUnitAssignment: metres, as the import assumes
        return 1.0


def _unnamed_panel(element: ifcopenshell.entity_instance, materials: tuple[str, ...]) -> bool:
    """A curtain wall's panel with no material is glazing, as the import takes it."""
    if not element.is_a("IfcPlate") or materials:
        return False
    parent = ifcopenshell.util.element.get_aggregate(element)
    return parent is not None and parent.is_a("IfcCurtainWall")


def _material_class(materials: tuple[str, ...]) -> str:
    for name in materials:
        kind = material_class(name)
        if kind != "other":
            return kind
    return "other"
