"""The geometry pass (bimnav.ifc.prisms): a prism for every product, its plan and heights those of
IfcOpenShell's own mesh of it in world coordinates; doors keep their meshes and get no prism."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom
import numpy as np
import pytest
import shapely
from shapely.geometry import box

from bimnav.ifc.context import ReadContext
from bimnav.ifc.prisms import read_prisms
from bimnav.ifc.reader import read_model
from bimnav.ifc.shapes import extruded_prism, kernel_meshes
from conftest import shared_ifc


def _world_boxes(model, products):
    """STEP id → (x_min, y_min, z_min, x_max, y_max, z_max) of IfcOpenShell's mesh, in metres."""
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", True)
    out = {}
    iterator = ifcopenshell.geom.iterator(settings, model, 1, include=products)
    if iterator.initialize():
        while True:
            shape = iterator.get()
            xyz = np.asarray(shape.geometry.verts).reshape(-1, 3)
            out[shape.id] = (*xyz.min(axis=0), *xyz.max(axis=0))
            if not iterator.next():
                break
    return out


@pytest.mark.parametrize("name", ["3rooms_Heater_AirTerminal_Table_with_SB.ifc", "ExampleHOM.ifc"])
def test_each_product_s_prism_spans_what_ifcopenshell_meshes_of_it(name):
    path = shared_ifc(name)
    context = ReadContext(ifcopenshell.open(str(path)), Path(path), use_space_boundaries=True, derive_rooms=None,
                          progress=False)
    f = context.file
    doors, windows = f.by_type("IfcDoor"), f.by_type("IfcWindow")
    products = [*f.by_type("IfcSpace"), *f.by_type("IfcWall"), *windows, *doors]
    done = []
    read_prisms(context, products, doors=doors, windows=windows, on_shape=lambda _: done.append(1))
    assert len(done) == len(products)  # the progress bar sees every product once
    assert not any(d.id() in context.prisms for d in doors) and all(d.id() in context.meshes for d in doors)
    reference = _world_boxes(f, [p for p in products if p not in doors])
    compared = 0
    for product in products:
        if product in doors or product.id() not in reference:
            continue
        x0, y0, z0, x1, y1, z1 = reference[product.id()]
        prism = context.prisms[product.id()]
        bounds = prism.footprint.bounds
        assert bounds == pytest.approx((x0, y0, x1, y1), abs=0.02), product
        assert (prism.z_min_m, prism.z_max_m) == pytest.approx((z0, z1), abs=0.02), product
        compared += 1
    assert compared >= len(products) - len(doors) - 1


def test_a_window_with_no_extrusion_of_its_own_takes_the_plan_of_the_opening_it_fills():
    """The duplex's two skylights are drawn as meshes; the plan of the box cut for each in the roof lies
    within the skylight as IfcOpenShell meshes it, and covers most of it."""
    path = shared_ifc("duplex.ifc")
    context = ReadContext(ifcopenshell.open(str(path)), Path(path), use_space_boundaries=True, derive_rooms=None,
                          progress=False)
    windows = context.file.by_type("IfcWindow")
    skylights = [w for w in windows if "Skylight" in (w.Name or "")]
    read_prisms(context, windows, doors=[], windows=windows, on_shape=lambda _: None)
    reference = _world_boxes(context.file, skylights)
    assert len(skylights) == 2
    for window in skylights:
        (fills,) = window.FillsVoids
        assert context.prisms[window.id()] == extruded_prism(fills.RelatingOpeningElement, context.placements)
        x0, y0, _, x1, y1, _ = reference[window.id()]
        plan = context.prisms[window.id()].footprint
        assert box(x0, y0, x1, y1).buffer(1e-3).contains(plan) and plan.area >= 0.7 * (x1 - x0) * (y1 - y0)


def _same_points(ours, theirs, tolerance=1e-9):
    """Whether every point of each set lies within ``tolerance`` of a point of the other."""
    gaps = np.linalg.norm(ours[:, None, :] - theirs[None, :, :], axis=2)
    return gaps.min(axis=1).max() <= tolerance and gaps.min(axis=0).max() <= tolerance


def test_meshes_made_while_the_extrusions_are_read_are_the_kernel_s_alone():
    """The kernel meshes the bodies that are no extrusions on its threads while the extrusions are read:
    their prisms are those of the meshes it gives run by itself (which are not kept); the doors made of
    extrusions keep the vertices of the kernel's mesh, read without it."""
    path = shared_ifc("duplex.ifc")
    context = ReadContext(ifcopenshell.open(str(path)), Path(path), use_space_boundaries=True, derive_rooms=None,
                          progress=False)
    f = context.file
    doors, windows = f.by_type("IfcDoor"), f.by_type("IfcWindow")
    products = [*f.by_type("IfcSpace"), *f.by_type("IfcWall"), *f.by_type("IfcSlab"), *windows, *doors]
    read_prisms(context, products, doors=doors, windows=windows, on_shape=lambda _: None)
    alone = kernel_meshes(f, products)
    assert context.meshes.keys() == {d.id() for d in doors}
    for door in doors:  # the duplex's doors are all (mapped) extrusions: none is meshed
        read = context.meshes[door.id()]
        assert len(read.faces) == 0 and _same_points(read.verts, alone[door.id()].verts), door
    meshed = [p for p in products if p not in doors and p not in windows
              and extruded_prism(p, context.placements, sideways=True) is None]
    assert meshed
    for product in meshed:
        prism, reference = context.prisms[product.id()], alone[product.id()].prism()
        assert prism.footprint.equals_exact(reference.footprint, 0.0), product
        assert (prism.z_min_m, prism.z_max_m) == (reference.z_min_m, reference.z_max_m)
    # read without the kernel now, by the kernel before: mapped extrusions, profiles standing upright
    direct = [p for p in products if p not in doors and extruded_prism(p, context.placements, mapped=False) is None
              and extruded_prism(p, context.placements, sideways=True) is not None]
    assert len(direct) >= 20
    for product in direct:
        prism, reference = context.prisms[product.id()], alone[product.id()].prism()
        assert prism.footprint.hausdorff_distance(reference.footprint) <= 1e-9, product
        assert (prism.z_min_m, prism.z_max_m) == pytest.approx((reference.z_min_m, reference.z_max_m), abs=1e-9)


def _differences(ours, reference, where="building"):
    """Where two values differ: shapes by more than 1e-9 m (Hausdorff), numbers by more than 1e-9, the
    rest at all; dataclasses, tuples and lists field by field."""
    if dataclasses.is_dataclass(ours) and not isinstance(ours, type):
        return [line for f in dataclasses.fields(ours)
                for line in _differences(getattr(ours, f.name), getattr(reference, f.name), f"{where}.{f.name}")]
    if isinstance(ours, (tuple, list)):
        if len(ours) != len(reference):
            return [f"{where}: {len(ours)} against {len(reference)}"]
        return [line for i, (a, b) in enumerate(zip(ours, reference)) for line in _differences(a, b, f"{where}[{i}]")]
    if isinstance(ours, shapely.Geometry):
        same = (ours.is_empty and reference.is_empty) or shapely.hausdorff_distance(ours, reference) <= 1e-9
        return [] if same else [f"{where}: {ours.wkt[:60]} against {reference.wkt[:60]}"]
    if isinstance(ours, float):
        return [] if abs(ours - reference) <= 1e-9 else [f"{where}: {ours} against {reference}"]
    return [] if ours == reference else [f"{where}: {ours!r:.60} against {reference!r:.60}"]


@pytest.mark.parametrize("name", ["Office_A_20110811.ifc", "duplex.ifc"])
def test_the_bodies_read_without_the_kernel_give_the_building_the_kernel_gives(load_real, name):
    """Mapped extrusions, profiles standing upright and the doors' vertices read directly give the building
    that meshing them gives (the reference reading: only plain vertical extrusions read without the kernel):
    every wall, space, door, window and column, to 1e-9 m."""
    path = shared_ifc(name)
    context = ReadContext(ifcopenshell.open(str(path)), path, use_space_boundaries=True, derive_rooms=None,
                          progress=False, direct=False)
    reference, _ = read_model(context)
    building = load_real(name)
    assert building.doors and building.walls and building.spaces and building.windows
    assert _differences(building, reference) == []
