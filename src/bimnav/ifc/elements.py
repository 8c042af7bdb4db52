"""The storeys and the elements that stand in the way: walls (curtain-wall parts among them), windows
and columns, each from its prism."""

from __future__ import annotations

from collections.abc import Iterable

import ifcopenshell
import numpy as np

from bimnav.building.model import Column, Storey, Wall, WallKind, Window
from bimnav.geometry.polygons import WallHole
from bimnav.ifc import relations
from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.shapes import Mesh

CurtainPart = tuple[ifcopenshell.entity_instance, WallKind, ifcopenshell.entity_instance]


def read_storeys(context: ReadContext) -> list[Storey]:
    """The storeys, lowest first, at the elevation of their placement (else of their attribute); only the
    context's one storey when it reads one."""
    storeys = []
    for storey in context.file.by_type("IfcBuildingStorey"):
        if context.storey is not None and storey != context.storey:
            continue
        if storey.ObjectPlacement is not None:
            elevation = float(context.placements.of(storey)[2, 3])
        else:
            elevation = float(storey.Elevation or 0.0) * context.scale
        storeys.append(Storey(storey.GlobalId, storey.Name or storey.GlobalId, round(elevation, 4)))
    return sorted(storeys, key=lambda s: s.elevation_m)


def curtain_parts(ifc_file: ifcopenshell.file) -> list[CurtainPart]:
    """Panels (IfcPlate) and mullions (IfcMember) of curtain walls, with their curtain wall.

    Curtain walls carry no body of their own: it lives in the aggregated parts.
    """
    parts = []
    for curtain in ifc_file.by_type("IfcCurtainWall"):
        for part in relations.parts_of(curtain):
            if part.is_a("IfcPlate"):
                parts.append((part, WallKind.CURTAIN_PANEL, curtain))
            elif part.is_a("IfcMember"):
                parts.append((part, WallKind.CURTAIN_MULLION, curtain))
    return parts


def read_walls(context: ReadContext, walls: Entities, parts: list[CurtainPart],
               holes: Iterable[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]] = ()) -> list[Wall]:
    """The walls, then the curtain-wall parts, with their materials and whether they are glass; each wall
    with the prisms of its ``holes`` (``(opening, wall)``: the openings no door or window fills)."""
    cut: dict[str, list[WallHole]] = {}
    for hole, host in holes:
        prism = context.prisms.get(hole.id())
        if prism is not None and not prism.footprint.is_empty:
            # no mesh where the hole is a vertical extrusion: its prism is exact
            triangles = _triangles(context.meshes.get(hole.id()))
            cut.setdefault(host.GlobalId, []).append(
                WallHole(prism.footprint, prism.z_min_m, prism.z_max_m, triangles))
    out = []
    for wall in walls:
        prism = context.prism(wall, "walls")
        if prism is None:
            continue
        materials, glass = relations.materials_of(wall)
        out.append(Wall(id=wall.GlobalId, name=wall.Name or "", storey=context.storey_id(wall),
                        footprint=prism.footprint, z_min_m=prism.z_min_m, z_max_m=prism.z_max_m,
                        materials=materials, is_glass=glass, holes=tuple(cut.get(wall.GlobalId, ())),
                        triangles=_triangles(context.meshes.get(wall.id()))))
    for part, kind, curtain in parts:
        prism = context.prism(part, "curtain-wall parts")
        if prism is None:
            continue
        materials, glass = relations.materials_of(part)
        # A panel is glazing unless its material says otherwise (an opaque spandrel).
        glass = glass or (kind is WallKind.CURTAIN_PANEL and not materials)
        out.append(Wall(id=part.GlobalId, name=part.Name or curtain.Name or "", storey=context.storey_id(curtain),
                        footprint=prism.footprint, z_min_m=prism.z_min_m, z_max_m=prism.z_max_m,
                        materials=materials, is_glass=glass, kind=kind, parent=curtain.GlobalId,
                        triangles=_triangles(context.meshes.get(part.id()))))
    return out


def read_railings(context: ReadContext, railings: Entities) -> list[Wall]:
    """The railings with a plan (walls of the kind RAILING), with their bodies where they slope (a ramp's)."""
    out = []
    for railing in railings:
        prism = context.prism(railing, "railings")
        if prism is not None:
            materials, glass = relations.materials_of(railing)
            out.append(Wall(id=railing.GlobalId, name=railing.Name or "", storey=context.storey_id(railing),
                            footprint=prism.footprint, z_min_m=prism.z_min_m, z_max_m=prism.z_max_m,
                            materials=materials, is_glass=glass, kind=WallKind.RAILING,
                            triangles=_triangles(context.meshes.get(railing.id()))))
    return out


def _triangles(mesh: Mesh | None) -> tuple[float, ...]:
    """A mesh's triangles as 9 floats each (to a hundredth of a millimetre), () for none."""
    return () if mesh is None else tuple(np.round(mesh.verts[mesh.faces], 5).ravel().tolist())


def read_windows(context: ReadContext, windows: Entities) -> list[Window]:
    """The windows with a plan."""
    out = []
    for window in windows:
        prism = context.prism(window, "windows")
        if prism is not None:
            out.append(Window(window.GlobalId, window.Name or "", context.storey_id(window), prism.footprint,
                              prism.z_min_m, prism.z_max_m))
    return out


def read_columns(context: ReadContext, columns: Entities) -> list[Column]:
    """The columns with a plan, and their materials."""
    out = []
    for column in columns:
        prism = context.prism(column, "columns")
        if prism is not None:
            out.append(Column(column.GlobalId, column.Name or "", context.storey_id(column), prism.footprint,
                              prism.z_min_m, prism.z_max_m, relations.materials_of(column)[0]))
    return out
