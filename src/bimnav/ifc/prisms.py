"""The geometry pass: a prism for every product read, from its extrusion where the model gives one
(no kernel), else from the kernel's mesh; doors keep their meshes, read in their own frame."""

from __future__ import annotations

from collections.abc import Callable

import ifcopenshell

from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.shapes import Prism, extruded_prism, kernel_meshes


def read_prisms(context: ReadContext, products: Entities, *,
                doors: Entities, windows: Entities,
                on_shape: Callable[[ifcopenshell.entity_instance], None]) -> None:
    """Fill ``context.prisms`` for ``products`` and ``context.meshes`` for what the kernel meshed (the
    doors, always); ``on_shape`` is called with each product done."""
    kernel_only = {e.id() for e in doors}
    window_ids = {e.id() for e in windows}
    for_kernel: list[ifcopenshell.entity_instance] = []
    for product in products:
        prism = None
        if product.id() not in kernel_only:
            prism = extruded_prism(product, context.placements)
            if prism is None and product.id() in window_ids:
                prism = _opening_prism(context, product)
        if prism is None:
            for_kernel.append(product)
        else:
            context.prisms[product.id()] = prism
            on_shape(product)
    context.meshes = kernel_meshes(context.file, for_kernel, on_shape=lambda key: on_shape(context.file.by_id(key)))
    for product in for_kernel:
        if product.id() in kernel_only:
            continue  # doors are read from their meshes in their own frame
        mesh = context.meshes.get(product.id())
        prism = mesh.prism() if mesh is not None else None
        if prism is not None:
            context.prisms[product.id()] = prism


def _opening_prism(context: ReadContext, element: ifcopenshell.entity_instance) -> Prism | None:
    # A window's opening is a plain box: its plan is the window's plan, for free.
    for fills in getattr(element, "FillsVoids", None) or ():
        return extruded_prism(fills.RelatingOpeningElement, context.placements)
    return None
