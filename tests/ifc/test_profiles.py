"""Placements, mapped items' transformations and profile rings read without the kernel, against
IfcOpenShell's own reading of the same entities."""

from __future__ import annotations

import ifcopenshell
import ifcopenshell.util.placement
import numpy as np
import pytest

from bimnav.ifc.profiles import axis2placement, curve_points, mapping_target, profile_rings
from conftest import shared_ifc


@pytest.fixture(scope="module")
def duplex():
    return ifcopenshell.open(str(shared_ifc("duplex.ifc")))


def test_axis_placements_are_ifcopenshell_s_matrices(duplex):
    placements = duplex.by_type("IfcAxis2Placement3D")
    assert len(placements) > 100
    for placement in placements:
        expected = np.asarray(ifcopenshell.util.placement.get_axis2placement(placement), dtype=float)
        assert np.allclose(axis2placement(placement, 1.0), expected, atol=1e-12), placement
    metres = axis2placement(placements[-1], 0.001)
    assert np.allclose(metres[:3, 3], np.asarray(placements[-1].Location.Coordinates) * 0.001)


def test_a_mapping_is_read_only_when_it_moves_without_turning_or_scaling():
    model = ifcopenshell.file(schema="IFC4")
    origin = model.createIfcCartesianPoint((1.0, 2.0, 3.0))
    plain = model.createIfcCartesianTransformationOperator3D(None, None, origin, 1.0, None)
    assert mapping_target(plain, 0.5)[:3, 3].tolist() == [0.5, 1.0, 1.5]
    scaled = model.createIfcCartesianTransformationOperator3D(None, None, origin, 2.0, None)
    turned = model.createIfcCartesianTransformationOperator3D(model.createIfcDirection((0.0, 1.0, 0.0)), None,
                                                              origin, None, None)
    assert mapping_target(scaled, 1.0) is None and mapping_target(turned, 1.0) is None


def test_a_profile_s_rings_are_its_polylines_and_a_rectangle_its_corners():
    model = ifcopenshell.file(schema="IFC4")
    square = [model.createIfcCartesianPoint(p) for p in ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0), (0.0, 0.0))]
    outline = model.createIfcPolyline(square)
    assert curve_points(outline).tolist() == [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0], [0.0, 0.0]]
    (ring,) = profile_rings(model.createIfcArbitraryClosedProfileDef("AREA", None, outline))
    assert ring.shape == (5, 2)
    position = model.createIfcAxis2Placement2D(model.createIfcCartesianPoint((10.0, 0.0)), None)
    (corners,) = profile_rings(model.createIfcRectangleProfileDef("AREA", None, position, 4.0, 2.0))
    assert sorted(map(tuple, corners.tolist())) == [(8.0, -1.0), (8.0, 1.0), (12.0, -1.0), (12.0, 1.0)]
    arc = model.createIfcIndexedPolyCurve(model.createIfcCartesianPointList2D(((0.0, 0.0), (1.0, 1.0), (2.0, 0.0))),
                                          [model.createIfcArcIndex((1, 2, 3))], None)
    assert curve_points(arc) is None  # arcs are the kernel's
