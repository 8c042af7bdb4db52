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
