"""The geometry pass: a prism for every product read, from its extrusion where the model gives one
(no kernel), else from the kernel's mesh; doors keep their meshes, read in their own frame."""

from __future__ import annotations

from collections.abc import Callable

import ifcopenshell
import numpy as np

from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.shapes import Mesh, Meshing, Prism, body_items, body_points, extruded_prism


def read_prisms(context: ReadContext, products: Entities, *,
                doors: Entities, windows: Entities,
                on_shape: Callable[[ifcopenshell.entity_instance], None], keep: Entities = (),
                sloped: Entities = ()) -> None:
    """Fill ``context.prisms`` for ``products`` and ``context.meshes`` for the doors (the vertices of their
    bodies, and from the kernel their meshes: the other meshes become prisms as they come and are not kept),
    for those of ``keep`` the kernel meshes (a prism too: the walls' holes, whose sections a lidar sees
    through), and for those of ``sloped`` whose bodies are no upright prisms (a wall clipped by a ramp's
    sloped plane: its plan at a height is less than its footprint) their meshes; ``on_shape`` is called
    with each product done.

    What the kernel must mesh in any case (the doors and bodies that are no extrusions) it meshes on its
    own threads, on every core, while the extrusions are read here; what turns out not to be a plain
    vertical extrusion follows it. With ``context.direct`` the doors made of extrusions and the bodies of
    mapped extrusions (and, but for ``keep`` and ``sloped``, of profiles standing upright) are read here too.
    """
    direct = context.direct
    door_points = {} if not direct else {
        d.id(): points for d in doors if (points := body_points(d, context.placements)) is not None}
    kernel_only = {e.id() for e in doors} - door_points.keys()
    kept = {e.id() for e in keep}
    may_slope = {e.id() for e in sloped}
    window_ids = {e.id() for e in windows}
    first = [p for p in products if p.id() in kernel_only or (
        p.id() not in window_ids and p.id() not in door_points and not _extrusions_only(p, context, mapped=direct))]
    first_ids = {p.id() for p in first}
    started = Meshing(context.file, first)
    later: list[ifcopenshell.entity_instance] = []
    for product in products:
        key = product.id()
        if key in first_ids:
            continue
        if key in door_points:
            context.meshes[key] = Mesh(door_points[key], _NO_FACES)
            on_shape(product)
            continue
        if key in may_slope and _tilted_clipping(product, context, mapped=direct):
            later.append(product)  # its plan is the extrusion's, its section at a height the kernel's
            continue
        prism = extruded_prism(product, context.placements, mapped=direct,
                               sideways=direct and key not in may_slope and key not in kept)
        if prism is None and key in window_ids:
            prism = _opening_prism(context, product)
        if prism is None:
            later.append(product)
        else:
            context.prisms[key] = prism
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


_NO_FACES = np.zeros((0, 3), dtype=int)


def _tilted_clipping(product: ifcopenshell.entity_instance, context: ReadContext, *, mapped: bool) -> bool:
    """Whether an item of the product's body is clipped by a plane neither level nor upright."""
    for item, matrix in body_items(product, context.placements, mapped=mapped) or ():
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


def _extrusions_only(product: ifcopenshell.entity_instance, context: ReadContext, *, mapped: bool) -> bool:
    # What extruded_prism can read at all: a body of extrusions, clipped or not, mapped or not (a cheap
    # look, no geometry).
    items = body_items(product, context.placements, mapped=mapped)
    return items is not None and all(
        item.is_a() in ("IfcExtrudedAreaSolid", "IfcBooleanClippingResult") for item, _ in items)


def _opening_prism(context: ReadContext, element: ifcopenshell.entity_instance) -> Prism | None:
    # A window's opening is a plain box: its plan is the window's plan, for free.
    for fills in getattr(element, "FillsVoids", None) or ():
        return extruded_prism(fills.RelatingOpeningElement, context.placements, mapped=context.direct)
    return None
