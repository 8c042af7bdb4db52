"""Storeys, walls, curtain-wall parts, windows and columns (bimnav.ifc.elements): the demo's against its
layout, the shared models' storeys against IfcOpenShell's placements, their curtain walls against the
catalog and the aggregation walked by hand."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.placement
import ifcopenshell.util.unit
import numpy as np
import pytest
from shapely.geometry import box

from bimnav.building import WallKind
from bimnav.building import demo as layout
from bimnav.ifc.elements import curtain_parts
from conftest import IFC_DIR, catalog_rows, leading_int

CATALOG = catalog_rows()
MODELS = sorted(CATALOG)


def test_each_wall_of_the_layout_is_its_centre_line_as_thick_as_it_is_and_of_its_materials(demo_building):
    walls = {w.name: w for w in demo_building.walls if w.parent is None}
    assert set(walls) == {w.name for w in layout.WALLS}
    for planned in layout.WALLS:
        wall = walls[planned.name]
        # the centre line, run on at each end under the envelope's half thickness (walls meet with no
        # gap), widened by half the wall's own
        (x0, y0), (x1, y1) = planned.start, planned.end
        run_on, half = layout.EXTERIOR_THICKNESS_M / 2, planned.thickness_m / 2
        across = (half, run_on) if x0 == x1 else (run_on, half)
        expected = box(min(x0, x1) - across[0], min(y0, y1) - across[1], max(x0, x1) + across[0], max(y0, y1) + across[1])
        assert wall.footprint.symmetric_difference(expected).area < 1e-6, planned.name
        assert (wall.z_min_m, wall.z_max_m) == pytest.approx((0.0, layout.WALL_HEIGHT_M))
        assert wall.materials == tuple(dict.fromkeys(layout.MATERIALS[planned.material]))  # each once
        assert wall.is_glass == (planned.material == "glass")
        assert wall.kind is WallKind.WALL


def test_the_curtain_wall_is_panels_of_glass_between_mullions_along_its_line(demo_building):
    parts = [w for w in demo_building.walls if w.parent is not None]
    panels = [w for w in parts if w.kind is WallKind.CURTAIN_PANEL]
    mullions = [w for w in parts if w.kind is WallKind.CURTAIN_MULLION]
    x0, x1 = layout.CURTAIN_WALL_X
    count = round((x1 - x0) / layout.CURTAIN_PANEL_WIDTH_M)
    assert (len(panels), len(mullions)) == (count, count + 1)
    assert all(p.is_glass and p.materials == (layout.CURTAIN_PANEL_MATERIAL,) for p in panels)
    assert not any(m.is_glass for m in mullions)
    assert len({p.parent for p in parts}) == 1
    line = box(x0 - 0.1, layout.CURTAIN_WALL_Y - 0.1, x1 + 0.1, layout.CURTAIN_WALL_Y + 0.1)
    assert all(line.contains(p.footprint) for p in parts)


def test_columns_and_windows_stand_where_the_layout_puts_them(demo_building):
    half = layout.COLUMN_SIZE_M / 2
    found = sorted(c.footprint.bounds for c in demo_building.columns)
    planned = sorted((x - half, y - half, x + half, y + half) for x, y in layout.COLUMNS)
    assert np.allclose(found, planned, atol=1e-6)
    windows = sorted(demo_building.windows, key=lambda w: w.footprint.bounds[1])
    assert np.allclose([(w.footprint.bounds[1], w.footprint.bounds[3]) for w in windows],
                       [(y - width / 2, y + width / 2) for _, y, width in layout.WINDOWS], atol=1e-6)
    east = layout.wall("W-EXT-E").start[0]
    assert all(w.footprint.bounds[0] < east < w.footprint.bounds[2] for w in windows)
    assert all(w.z_min_m > 0.5 and w.z_max_m <= layout.WALL_HEIGHT_M for w in windows)


@pytest.mark.parametrize("name", MODELS)
def test_storeys_are_at_the_height_of_their_placement_lowest_first(load_real, name):
    model = ifcopenshell.open(str(IFC_DIR / name))
    scale = ifcopenshell.util.unit.calculate_unit_scale(model)
    expected = {}
    for storey in model.by_type("IfcBuildingStorey"):
        if storey.ObjectPlacement is not None:
            expected[storey.GlobalId] = ifcopenshell.util.placement.get_local_placement(storey.ObjectPlacement)[2, 3]
        else:
            expected[storey.GlobalId] = (storey.Elevation or 0.0)
        expected[storey.GlobalId] *= scale
    storeys = load_real(name).storeys
    assert {s.id: s.elevation_m for s in storeys} == pytest.approx(expected, abs=1e-3)
    assert np.allclose([s.elevation_m for s in storeys], sorted(expected.values()), atol=1e-3)


def _aggregated(element):
    out = []
    for rel in element.IsDecomposedBy or ():
        for part in rel.RelatedObjects:
            out += [part, *_aggregated(part)]
    return out


@pytest.mark.parametrize("name", ["02.ifc", "04.ifc", "tested_sample_project.ifc"])
def test_curtain_wall_parts_are_their_plates_and_members(name):
    model = ifcopenshell.open(str(IFC_DIR / name))
    curtains, aggregated = leading_int(CATALOG[name]["IfcCurtainWall (aggregated parts)"]), \
        int(CATALOG[name]["IfcCurtainWall (aggregated parts)"].split("(")[1].rstrip(")"))
    assert len(model.by_type("IfcCurtainWall")) == curtains
    every = [p for c in model.by_type("IfcCurtainWall") for p in _aggregated(c)]
    assert len(every) == aggregated
    parts = curtain_parts(model)
    kept = [p for p in every if p.is_a("IfcPlate") or p.is_a("IfcMember")]
    assert sorted(p.id() for p, _, _ in parts) == sorted(p.id() for p in kept)
    for part, kind, curtain in parts:
        assert kind is (WallKind.CURTAIN_PANEL if part.is_a("IfcPlate") else WallKind.CURTAIN_MULLION)
        assert part in _aggregated(curtain)


def test_the_railings_are_read_with_their_bodies_where_they_slope(load_real):
    """04.ifc's railings (oracle: IfcOpenShell's list of its IfcRailings): a railing along the ramp, rising
    more than a metre, is cut at a height from its body, a stretch of its plan."""
    from bimnav.geometry.polygons import section_of_mesh
    from conftest import shared_ifc

    building = load_real("04.ifc")
    expected = {r.GlobalId for r in ifcopenshell.open(str(shared_ifc("04.ifc"))).by_type("IfcRailing") if r.Representation}
    assert {r.id for r in building.railings} == expected and len(expected) >= 5
    assert {r.kind for r in building.railings} == {WallKind.RAILING} and not {r.id for r in building.walls} & expected
    shaped = [r for r in building.railings if r.triangles]  # no upright prism
    cuts = [section_of_mesh(np.asarray(r.triangles).reshape(-1, 3, 3), (r.z_min_m + r.z_max_m) / 2) for r in shaped]
    assert all(0 < c.area and c.difference(r.footprint.buffer(1e-4)).area < 1e-9 for r, c in zip(shaped, cuts))
    # along the ramp: at mid-height, a short stretch of the plan
    assert [r.name for r, c in zip(shaped, cuts) if c.area < 0.5 * r.footprint.area]
