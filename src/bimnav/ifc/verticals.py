"""Stairs, ramps and lifts: which elements they are, their plans, and the storeys they join."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.element

from bimnav.building.connectors import land, stairwells
from bimnav.building.model import Space, Storey, VerticalConnection
from bimnav.geometry.polygons import union_footprints
from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.relations import parts_of

VERTICAL_CLASSES = {"IfcStair": "stair", "IfcRamp": "ramp", "IfcStairFlight": "stair", "IfcRampFlight": "ramp",
                    "IfcTransportElement": "lift"}
_TRANSPORT_KINDS = {"ELEVATOR": "lift", "ESCALATOR": "stair", "NOTDEFINED": "lift", "USERDEFINED": "lift", "": "lift"}


def vertical_elements(ifc_file: ifcopenshell.file) -> list[ifcopenshell.entity_instance]:
    """The stairs, ramps and lifts of the model, each once (a flight of a stair is read with it)."""
    return [e for cls in VERTICAL_CLASSES for e in ifc_file.by_type(cls) if connection_kind(e) is not None]


def connection_kind(element: ifcopenshell.entity_instance) -> str | None:
    """``stair``, ``ramp`` or ``lift``; None for a flight that is part of a stair or ramp (read with it)
    and for a transport element that is no lift or escalator (a crane, a moving walkway)."""
    if element.is_a("IfcStairFlight") or element.is_a("IfcRampFlight"):
        whole = ifcopenshell.util.element.get_aggregate(element)
        if whole is not None and (whole.is_a("IfcStair") or whole.is_a("IfcRamp")):
            return None
    if element.is_a("IfcTransportElement"):
        own = getattr(element, "PredefinedType", None) or getattr(element, "OperationType", None)
        typed = ifcopenshell.util.element.get_type(element)
        kind = str(own or (getattr(typed, "PredefinedType", None) if typed is not None else None) or "")
        return _TRANSPORT_KINDS.get(kind)
    return next(k for cls, k in VERTICAL_CLASSES.items() if element.is_a(cls))


def vertical_parts(element: ifcopenshell.entity_instance) -> list[ifcopenshell.entity_instance]:
    """The parts of a stair or ramp that make its plan: flights and landings, not railings."""
    return [
        part for part in parts_of(element)
        if part.is_a("IfcStairFlight") or part.is_a("IfcRampFlight") or part.is_a("IfcSlab")
    ]


def read_verticals(context: ReadContext, verticals: Entities) -> list[VerticalConnection]:
    """Each stair, ramp or lift with the plan and heights of it and its parts; one without is said."""
    out = []
    for element in verticals:
        pieces = [element, *vertical_parts(element)]
        prisms = [context.prisms[p.id()] for p in pieces if p.id() in context.prisms]
        footprint = union_footprints(p.footprint for p in prisms)
        if footprint.is_empty:
            context.problem("stairs, ramps and lifts without geometry (skipped)", element)
            continue
        heights = (min(p.z_min_m for p in prisms), max(p.z_max_m for p in prisms))
        out.append(VerticalConnection(element.GlobalId, element.Name or "", str(connection_kind(element)),
                                      context.storey_id(element), footprint, z_range_m=heights))
    return out


def landed(context: ReadContext, connections: list[VerticalConnection], storeys: list[Storey],
           spaces: list[Space]) -> list[VerticalConnection]:
    """The connections with the storeys and spaces each opens onto, and the stairwells drawn only as
    spaces; in a model of several storeys, those that reach a single one are said."""
    out = [land(c, storeys, spaces) for c in connections]
    out += stairwells(spaces, storeys, out)
    alone = [f"{c.kind} {c.label!r}" for c in out if len(c.landings) < 2]
    if alone and len(storeys) > 1:
        context.problems["stairs, ramps and lifts that reach only one storey (no way up or down)"].extend(alone)
    return out
