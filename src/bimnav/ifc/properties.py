"""One element's identity and property sets, as a BIM viewer shows them when the element is picked.

The property sets (and quantity sets) of an element are IfcOpenShell's
(:func:`ifcopenshell.util.element.get_psets`): those of its type first, overridden by its own, as
IFC defines them. Values are what the file holds (text, numbers, booleans); a list, an enumeration or
a reference stays as its text, so that every value goes over JSON unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.element

from bimnav.errors import UnknownElementError
from bimnav.ifc import relations

Value = str | float | int | bool | None


@dataclass(frozen=True)
class ElementProperties:
    """What a picked element shows: its class, name, storey (GlobalId and name) and property sets."""

    global_id: str
    ifc_class: str
    name: str
    storey: str | None
    storey_name: str | None
    property_sets: dict[str, dict[str, Value]]


def element_properties(ifc_file: ifcopenshell.file, global_id: str, *, source: str | Path = "the model") -> ElementProperties:
    """The element of ``ifc_file`` whose GlobalId is ``global_id``; :class:`UnknownElementError` (naming
    the id and ``source``) when none is, or when it names something that is no element (a space's
    GlobalId is a room's, not an element's)."""
    try:
        element = ifc_file.by_guid(global_id)
    except RuntimeError:  # IfcOpenShell's answer to a GlobalId it does not hold
        element = None
    if element is None or not element.is_a("IfcElement"):
        what = f"an {element.is_a()}, not an element" if element is not None else "no element has it"
        raise UnknownElementError(f"GlobalId {global_id!r} in {Path(source).name}: {what}")
    storey = relations.storey_of(element)
    sets = ifcopenshell.util.element.get_psets(element)
    return ElementProperties(element.GlobalId, element.is_a(), element.Name or "",
                             storey.GlobalId if storey is not None else None,
                             (storey.Name or storey.GlobalId) if storey is not None else None,
                             {name: {key: _plain(value) for key, value in values.items() if key != "id"}
                              for name, values in sorted(sets.items())})


def _plain(value: object) -> Value:
    """A property's value as JSON carries it: text, a finite number, a boolean or null; anything else as text."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if value == value and abs(value) != float("inf") else str(value)
    if isinstance(value, list | tuple):
        return ", ".join(str(_plain(v)) for v in value)
    return str(value)
