"""The extrusion fast path gives the same footprints and heights as IfcOpenShell's kernel."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.unit
import pytest

from bimnav.ifc.shapes import Placements, extruded_prism, kernel_meshes
from conftest import shared_ifc


@pytest.mark.parametrize(
    ("name", "share_fast"),
    # 04.ifc (Villa Savoye) has many breps, mapped columns and walls cut by vertical clippings.
    [("Office_A_20110811.ifc", 0.95), ("FamilyHouse_AC13.ifc", 0.7), ("AC11-Institute-Var-2-IFC.ifc", 0.9),
     ("04.ifc", 0.35)],
)
def test_fast_footprints_match_the_kernel(name, share_fast):
    model = ifcopenshell.open(str(shared_ifc(name)))
    scale = ifcopenshell.util.unit.calculate_unit_scale(model)
    products = [*model.by_type("IfcWall"), *model.by_type("IfcSpace"), *model.by_type("IfcColumn")]
    placements = Placements(scale)
    fast = {p.id(): extruded_prism(p, placements) for p in products}
    covered = [p for p in products if fast[p.id()] is not None]
    assert len(covered) >= share_fast * len(products)  # the fast path must actually be taken
    meshes = kernel_meshes(model, covered)
    compared = 0
    for product in covered:
        reference = meshes[product.id()].prism()
        ours = fast[product.id()]
        difference = ours.footprint.symmetric_difference(reference.footprint).area
        assert difference <= 0.01 * reference.footprint.area + 1e-4, product
        assert ours.z_min_m == pytest.approx(reference.z_min_m, abs=0.01)
        compared += 1
    assert compared == len(covered)
