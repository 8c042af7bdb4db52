"""The big-model generator (benchmarks/make_big_ifc.py) on a small target: an IFC2X3 source (duplex.ifc) written
as IFC4, its storeys stacked twice in each of two buildings; every copy has the source's elements, relations
and placements of its own, checked against the source model read by IfcOpenShell."""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.placement
import numpy as np
import pytest

from conftest import shared_ifc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import make_big_ifc  # noqa: E402

KINDS = ["IfcDoor", "IfcSpace", "IfcWall", "IfcWindow", "IfcSlab", "IfcRelSpaceBoundary", "IfcMaterial",
         "IfcRelContainedInSpatialStructure", "IfcRelAssociatesMaterial", "IfcRelDefinesByProperties"]
COPIES = 4  # 5 MB of a 2.4 MB source: 3 copies, at most 2 of its 4 storeys' sets to a building, so 2 buildings


@pytest.fixture(scope="module")
def source():
    return ifcopenshell.open(str(shared_ifc("duplex.ifc")))


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    out = tmp_path_factory.mktemp("big") / "big.ifc"
    assert make_big_ifc.main([str(out), "--source", str(shared_ifc("duplex.ifc")), "--target-mb", "5",
                              "--storeys", "8"]) == 0
    return ifcopenshell.open(str(out))


def test_the_plan_takes_whole_storey_sets_and_as_many_buildings_as_the_size_needs():
    assert make_big_ifc.plan(4_000_000, 3, target_mb=200, storeys=40, buildings=None) == make_big_ifc.Plan(13, 4)
    assert make_big_ifc.plan(4_000_000, 3, target_mb=1, storeys=40, buildings=None) == make_big_ifc.Plan(1, 1)
    assert make_big_ifc.plan(4_000_000, 3, target_mb=200, storeys=2, buildings=3) == make_big_ifc.Plan(1, 3)


def test_big_model_is_ifc4_with_every_element_copied_once_per_storey_set(source, big):
    model = big
    assert source.schema == "IFC2X3" and model.schema == "IFC4"
    assert len(model.by_type("IfcBuilding")) == 2 and len(model.by_type("IfcSite")) == 1
    assert len(model.by_type("IfcProject")) == 1
    storeys = model.by_type("IfcBuildingStorey")
    assert len(storeys) == COPIES * len(source.by_type("IfcBuildingStorey"))
    for kind in KINDS:
        assert len(model.by_type(kind)) == COPIES * len(source.by_type(kind)), kind
    # the site's placement is shared, each building has one, every other placement is a storey set's
    placements = len(source.by_type("IfcLocalPlacement"))
    assert len(model.by_type("IfcLocalPlacement")) == 1 + 2 + COPIES * (placements - 2)
    roots = [e.GlobalId for e in model.by_type("IfcRoot")]
    assert len(roots) == len(set(roots))
    assert len({s.Name for s in storeys}) == len(storeys)
    for building in model.by_type("IfcBuilding"):
        below = [s for rel in building.IsDecomposedBy for s in rel.RelatedObjects]
        assert len(below) == 2 * len(source.by_type("IfcBuildingStorey"))


def test_each_copy_stands_in_its_own_place(source, big):
    model = big

    def origins(ifc, kind):
        return np.array([ifcopenshell.util.placement.get_local_placement(e.ObjectPlacement)[:3, 3]
                         for e in ifc.by_type(kind)])

    for kind in ("IfcDoor", "IfcSpace"):
        copied, original = origins(model, kind), origins(source, kind)
        assert len(np.unique(copied.round(3), axis=0)) == COPIES * len(np.unique(original.round(3), axis=0))
        # the first copy is the source itself
        assert np.allclose(np.sort(copied[: len(original)], axis=0), np.sort(original, axis=0))
    elevations = Counter(round(float(s.Elevation), 3) for s in model.by_type("IfcBuildingStorey"))
    assert len(elevations) == 2 * len(source.by_type("IfcBuildingStorey")) and set(elevations.values()) == {2}
