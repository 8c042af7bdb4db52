"""The spaces: the model's IfcSpaces, the rooms derived where it has none, and what bounds each."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import replace

from shapely import STRtree

from bimnav.building.boundaries import Boundary, bounding_summary
from bimnav.building.model import Column, Space, Storey, Wall, Window
from bimnav.geometry.polygons import Footprint
from bimnav.ifc import relations
from bimnav.ifc.context import Entities, ReadContext

DERIVE_BAND_M = (0.1, 1.8)  # what stands in this band above a floor bounds the rooms derived on it


def read_spaces(context: ReadContext, spaces: Entities) -> list[Space]:
    """The IfcSpaces with a plan: names, storey, footprint and property sets."""
    out = []
    for space in spaces:
        prism = context.prism(space, "spaces")
        if prism is None:
            continue
        out.append(Space(id=space.GlobalId, name=(space.Name or "").strip(), long_name=(space.LongName or "").strip(),
                         storey=context.storey_id(space), footprint=prism.footprint,
                         properties=relations.properties(space)))
    return out


def derived_spaces(context: ReadContext, spaces: list[Space], storeys: list[Storey],
                   obstacles: Sequence[Wall | Column | Window],
                   doors: Entities) -> list[Space]:
    """Rooms found from the walls and doors on each storey with no IfcSpace and, in a model that has
    some, with doors (on every storey, in place of the model's, when asked), named R-01, R-02, … over
    the building."""
    with_spaces = {s.storey for s in spaces}
    with_doors = {context.storey_of(d) for d in doors}
    kept = [s for s in spaces if not context.derive]
    derived: list[Space] = []
    for storey in storeys:
        # a storey left without IfcSpace in a model that has some elsewhere is a foundation or a roof
        # unless people walk in and out of it: it has doors
        if not context.derive and (storey.id in with_spaces or (spaces and storey.id not in with_doors)):
            continue
        low, high = storey.elevation_m + DERIVE_BAND_M[0], storey.elevation_m + DERIVE_BAND_M[1]
        plans = [o.footprint for o in obstacles if o.storey == storey.id and o.z_min_m < high and o.z_max_m > low]
        plans += [context.door_frame(d).footprint for d in doors if context.storey_of(d) == storey.id]
        found = _derive_rooms(plans) if plans else []
        for footprint in found:
            number = len(derived) + 1
            derived.append(Space(f"{storey.id}:R-{number:02d}", f"R-{number:02d}", "", storey.id, footprint,
                                 derived=True))
        if found:
            context.notes.append(f"{len(found)} rooms derived from the walls and doors of {storey.name} "
                                 f"({'asked for' if context.derive else 'it has no IfcSpace'}): R-…")
    return kept + derived


def bounded_spaces(spaces: list[Space], walls: list[Wall], windows: list[Window]) -> list[Space]:
    """Spaces with the materials and glazing of what bounds them, storey by storey."""
    by_storey: dict[str | None, list[Boundary]] = defaultdict(list)
    for wall in walls:
        by_storey[wall.storey].append(Boundary(wall.footprint, wall.materials, wall.is_glass))
    for window in windows:
        by_storey[window.storey].append(Boundary(window.footprint, (), True))
    trees = {k: STRtree([b.footprint for b in v]) for k, v in by_storey.items()}
    out = []
    for space in spaces:
        boundaries = by_storey.get(space.storey, [])
        if not boundaries:
            out.append(space)
            continue
        materials, glazed = bounding_summary(space.footprint, boundaries, trees[space.storey])
        out.append(replace(space, wall_materials=materials, glazed_fraction=glazed))
    return out


def _derive_rooms(plans: list[Footprint]) -> list[Footprint]:
    from bimnav.building.derived_rooms import derive_rooms  # SciPy's imagery: only for a storey it derives

    return derive_rooms(plans)
