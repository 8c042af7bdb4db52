"""Reading IFC relationships: containment, materials, types and property sets."""

from __future__ import annotations

from typing import Any

import ifcopenshell
import ifcopenshell.util.element

from bimnav.building.materials import is_glass_material


def storey_of(element: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
    """The IfcBuildingStorey an element belongs to, through containment and aggregation.

    A curtain-wall plate is aggregated by its curtain wall, which a storey contains; a space is
    aggregated by its storey; furniture may be contained in a space.
    """
    current = element
    for _ in range(16):
        parent = ifcopenshell.util.element.get_container(current) or ifcopenshell.util.element.get_aggregate(
            current
        )
        if parent is None:
            return None
        if parent.is_a("IfcBuildingStorey"):
            return parent
        current = parent
    return None


class StoreyIndex:
    """:func:`storey_of` for the elements of a whole file, from its relationships read once.

    ``storey_of`` walks IfcOpenShell's inverse attributes one element at a time (half a millisecond each);
    this reads every containment, aggregation, nesting, filling and voiding of the file in one pass and
    walks the same way up plain dictionaries, as ``ifcopenshell.util.element.get_container`` and
    ``get_aggregate`` do.
    """

    def __init__(self, ifc_file: ifcopenshell.file) -> None:
        self._contained: dict[int, ifcopenshell.entity_instance] = {}
        for rel in ifc_file.by_type("IfcRelContainedInSpatialStructure"):
            structure = rel.RelatingStructure
            for element in rel.RelatedElements or ():
                self._contained.setdefault(element.id(), structure)
        self._aggregate = _wholes(ifc_file, "IfcRelAggregates", "RelatedObjects", "RelatingObject")
        # the parent of an element that no structure contains, in get_parent's order of preference
        self._parent = {**_wholes(ifc_file, "IfcRelVoidsElement", "RelatedOpeningElement", "RelatingBuildingElement"),
                        **_wholes(ifc_file, "IfcRelFillsElement", "RelatedBuildingElement", "RelatingOpeningElement"),
                        **_wholes(ifc_file, "IfcRelNests", "RelatedObjects", "RelatingObject"),
                        **self._aggregate}
        self._storeys: dict[int, ifcopenshell.entity_instance | None] = {}

    def _container(self, element: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
        for _ in range(16):
            key = element.id()
            if key in self._contained:
                return self._contained[key]
            parent = self._parent.get(key)
            if parent is None:
                return None
            element = parent
        return None

    def storey_of(self, element: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
        """The IfcBuildingStorey the element belongs to (as :func:`storey_of` finds it), else None."""
        key = element.id()
        if key not in self._storeys:
            self._storeys[key] = self._walk(element)
        return self._storeys[key]

    def _walk(self, element: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
        current = element
        for _ in range(16):
            parent = self._container(current) or self._aggregate.get(current.id())
            if parent is None:
                return None
            if parent.is_a("IfcBuildingStorey"):
                return parent
            current = parent
        return None


def _wholes(ifc_file: ifcopenshell.file, kind: str, parts: str, whole: str) -> dict[int, ifcopenshell.entity_instance]:
    """For each part (STEP id) of the relationships ``kind``, its whole (the first relationship naming it)."""
    out: dict[int, ifcopenshell.entity_instance] = {}
    for rel in ifc_file.by_type(kind):
        related = getattr(rel, parts)
        for part in related if isinstance(related, tuple) else (related,):
            if part is not None:
                out.setdefault(part.id(), getattr(rel, whole))
    return out


def materials_of(element: ifcopenshell.entity_instance) -> tuple[tuple[str, ...], bool]:
    """``(names, is_glass)`` of every material of an element or its type.

    Single materials, layer, constituent and profile sets all count; an element is glass when
    one of its materials is, by name or (IFC4) by category.
    """
    names: list[str] = []
    glass = False
    for material in ifcopenshell.util.element.get_materials(element, should_inherit=True):
        name = (material.Name or "").strip()
        if name and name != "<Unnamed>" and name not in names:
            names.append(name)
        glass = glass or is_glass_material(name) or is_glass_material(getattr(material, "Category", None))
    return tuple(names), glass


def door_operation(door: ifcopenshell.entity_instance) -> str:
    """OperationType from the door (IFC4), else its IfcDoorType / IfcDoorStyle (IFC2X3)."""
    own = getattr(door, "OperationType", None)
    if own and own != "NOTDEFINED":
        return str(own)
    door_type = ifcopenshell.util.element.get_type(door)
    typed = getattr(door_type, "OperationType", None) if door_type is not None else None
    return str(typed) if typed else "NOTDEFINED"


def properties(element: ifcopenshell.entity_instance) -> dict[str, dict[str, Any]]:
    """Property sets (and quantity sets) of an element and its type, as plain JSON-able values."""
    out: dict[str, dict[str, Any]] = {}
    for pset, values in ifcopenshell.util.element.get_psets(element).items():
        plain = {k: v for k, v in values.items() if k != "id" and isinstance(v, (str, int, float, bool))}
        if plain:
            out[pset] = plain
    return out


def is_one_way(element: ifcopenshell.entity_instance) -> bool:
    """A door is one-way when a property ``OneWay`` of it or its type is true (any property set)."""
    definitions = [rel.RelatingPropertyDefinition for rel in getattr(element, "IsDefinedBy", None) or ()
                   if rel.is_a("IfcRelDefinesByProperties")]
    element_type = ifcopenshell.util.element.get_type(element)
    definitions += list(getattr(element_type, "HasPropertySets", None) or ())
    for pset in definitions:
        for prop in getattr(pset, "HasProperties", None) or ():
            if prop.Name == "OneWay" and prop.is_a("IfcPropertySingleValue") and prop.NominalValue is not None:
                if prop.NominalValue.wrappedValue is True:
                    return True
    return False


def host_element(door: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
    """The wall (or other element) whose opening a door or window fills."""
    for fills in getattr(door, "FillsVoids", None) or ():
        opening = fills.RelatingOpeningElement
        for voids in getattr(opening, "VoidsElements", None) or ():
            return voids.RelatingBuildingElement
    return None


def space_boundary_links(ifc_file: ifcopenshell.file) -> dict[int, set[str]]:
    """For each building element (STEP id), the GlobalIds of the IfcSpaces its space boundaries name."""
    links: dict[int, set[str]] = {}
    for boundary in ifc_file.by_type("IfcRelSpaceBoundary"):
        space = boundary.RelatingSpace
        element = boundary.RelatedBuildingElement
        if space is None or element is None or not space.is_a("IfcSpace"):
            continue
        links.setdefault(element.id(), set()).add(space.GlobalId)
    return links


def parts_of(element: ifcopenshell.entity_instance) -> list[ifcopenshell.entity_instance]:
    """The element's parts, nested, in the file's order (IfcOpenShell gives a set: its order changes
    from one run to the next, and with it the order of the building's walls)."""
    return sorted(ifcopenshell.util.element.get_decomposition(element), key=lambda part: part.id())
