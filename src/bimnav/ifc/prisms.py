"""The geometry pass: a prism for every product read, from its extrusion where the model gives one
(no kernel), else from the kernel's mesh; doors keep their meshes, read in their own frame."""

from __future__ import annotations

from collections.abc import Callable

import ifcopenshell
import numpy as np

from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.shapes import Mesh, Meshing, Prism, body_representation, extruded_prism


def read_prisms(context: ReadContext, products: Entities, *,
                doors: Entities, windows: Entities,
                on_shape: Callable[[ifcopenshell.entity_instance], None], keep: Entities = (),
                sloped: Entities = ()) -> None:
    """Fill ``context.prisms`` for ``products`` and ``context.meshes`` for the doors (always meshed: the
    other meshes become prisms as they come and are not kept), for those of ``keep`` the kernel meshes
    (a prism too: the walls' holes, whose sections a lidar sees through), and for those of ``sloped``
    whose bodies are no upright prisms (a wall clipped by a ramp's sloped plane: its plan at a height is
    less than its footprint) their meshes; ``on_shape`` is called with each product done.

    What the kernel must mesh in any case (the doors, bodies that are not extrusions) it meshes on its
    own threads, on every core, while the extrusions are read here; what turns out not to be a plain
    vertical extrusion follows it.
    """
    kernel_only = {e.id() for e in doors}
    kept = {e.id() for e in keep}
    may_slope = {e.id() for e in sloped}
    window_ids = {e.id() for e in windows}
    first = [p for p in products if p.id() in kernel_only or (p.id() not in window_ids and not _extrusions_only(p))]
    first_ids = {p.id() for p in first}
    started = Meshing(context.file, first)
    later: list[ifcopenshell.entity_instance] = []
    for product in products:
        if product.id() in first_ids:
            continue
        if product.id() in may_slope and _tilted_clipping(product, context):
            later.append(product)  # its plan is the extrusion's, its section at a height the kernel's
            continue
        prism = extruded_prism(product, context.placements)
        if prism is None and product.id() in window_ids:
            prism = _opening_prism(context, product)
        if prism is None:
            later.append(product)
        else:
            context.prisms[product.id()] = prism
            on_shape(product)
    for meshing in (started, Meshing(context.file, later)):
        for key, mesh in meshing:  # streamed: only the doors' meshes are kept
            if key in kernel_only:
                context.meshes[key] = mesh  # doors are read from their meshes in their own frame
            elif (prism := mesh.prism()) is not None:
                context.prisms[key] = prism
                if key in kept or (key in may_slope and not _upright(mesh)):
                    context.meshes[key] = mesh
            on_shape(context.file.by_id(key))


def _tilted_clipping(product: ifcopenshell.entity_instance, context: ReadContext) -> bool:
    """Whether an item of the product's body is clipped by a plane neither level nor upright."""
    rep = body_representation(product)
    matrix = context.placements.of(product)
    for item in rep.Items if rep is not None else ():
        while item.is_a("IfcBooleanClippingResult"):
            surface = getattr(item.SecondOperand, "BaseSurface", None)
            if surface is not None and surface.is_a("IfcPlane"):
                normal = matrix[:3, :3] @ context.placements.axis(surface.Position)[:3, 2]
                if 1e-4 < abs(normal[2]) < 1 - 1e-4:
                    return True
            item = item.FirstOperand
    return False


def _upright(mesh: Mesh) -> bool:
    """Whether every vertex is at the mesh's lowest or highest height (within a millimetre): an upright prism."""
    z = mesh.verts[:, 2]
    return bool(np.all((z - z.min() < 1e-3) | (z.max() - z < 1e-3)))


def _extrusions_only(product: ifcopenshell.entity_instance) -> bool:
    # What extruded_prism can read at all: a body of extrusions, clipped or not (a cheap look, no geometry).
    rep = body_representation(product)
    return rep is not None and bool(rep.Items) and all(
        item.is_a() in ("IfcExtrudedAreaSolid", "IfcBooleanClippingResult") for item in rep.Items)


def _opening_prism(context: ReadContext, element: ifcopenshell.entity_instance) -> Prism | None:
    # A window's opening is a plain box: its plan is the window's plan, for free.
    for fills in getattr(element, "FillsVoids", None) or ():
        return extruded_prism(fills.RelatingOpeningElement, context.placements)
    return None
