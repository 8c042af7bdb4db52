"""Found assets into a copy of the model and back: each an IfcBuildingElementProxy in its space (or
storey) with a BIMNAV_Asset property set, checked with IfcOpenShell's own reading of the copy."""

from __future__ import annotations

import hashlib

import ifcopenshell
import ifcopenshell.util.element
import ifcopenshell.util.placement
import numpy as np
import pytest

from bimnav.building import Asset
from bimnav.errors import BimnavError
from bimnav.ifc import load_building
from bimnav.ifc.assets import OBJECT_TYPE, PSET, write_assets
from conftest import shared_ifc


def _assets(building, rng):
    room = building.space("SALLE D'ESSAI")
    storey = room.storey
    inside = room.footprint.representative_point()
    return [
        Asset("A1", "pump", storey, room.id, (inside.x, inside.y, float(rng.uniform(0, 2))),
              (float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.05, 0.5))), int(rng.integers(1, 99)),
              "2026-05-04T10:00:00Z"),
        Asset("A2", "", storey, None, tuple(float(v) for v in rng.uniform(1, 20, size=3))),
    ]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_assets_written_into_a_copy_come_back_as_written(demo_ifc, demo_building, tmp_path, seed):
    before = hashlib.sha256(demo_ifc.read_bytes()).hexdigest()
    assets = _assets(demo_building, np.random.default_rng(seed))
    copy = write_assets(demo_ifc, tmp_path / "with-assets.ifc", assets)
    assert hashlib.sha256(demo_ifc.read_bytes()).hexdigest() == before  # the model itself untouched

    back = {a.id: a for a in load_building(copy, cache=False).assets}
    assert set(back) == {"A1", "A2"}
    for asset in assets:
        got = back[asset.id]
        assert got.position == pytest.approx(asset.position, abs=1e-6) and got.std_m == pytest.approx(asset.std_m)
        assert (got.storey, got.space, got.detections, got.detected_at) == \
            (asset.storey, asset.space, asset.detections, asset.detected_at)
        assert got.name == (asset.name or asset.id) and got.global_id

    model = ifcopenshell.open(str(copy))  # the copy as IfcOpenShell reads it
    proxies = {p.GlobalId: p for p in model.by_type("IfcBuildingElementProxy") if p.ObjectType == OBJECT_TYPE}
    assert set(proxies) == {a.global_id for a in back.values()}
    for asset in assets:
        proxy = proxies[back[asset.id].global_id]
        values = ifcopenshell.util.element.get_psets(proxy)[PSET]
        assert values["BeaconId"] == asset.id and values["Detections"] == asset.detections
        placed = ifcopenshell.util.placement.get_local_placement(proxy.ObjectPlacement)[:3, 3]
        assert placed == pytest.approx(asset.position, abs=1e-6)  # the demo is in metres
        container = ifcopenshell.util.element.get_container(proxy)
        assert container.GlobalId == (asset.space or asset.storey)


def test_a_model_in_millimetres_gets_its_assets_in_millimetres(tmp_path):
    source = shared_ifc("FamilyHouse_AC13.ifc")  # authored in millimetres
    building = load_building(source)
    storey = building.storeys[0].id
    copy = write_assets(source, tmp_path / "house.ifc", [Asset("B7", "drill", storey, None, (2.5, 3.0, 1.0))])
    proxy = next(p for p in ifcopenshell.open(str(copy)).by_type("IfcBuildingElementProxy") if p.ObjectType == OBJECT_TYPE)
    assert ifcopenshell.util.placement.get_local_placement(proxy.ObjectPlacement)[:3, 3] == \
        pytest.approx((2500.0, 3000.0, 1000.0), abs=1e-3)
    (back,) = load_building(copy, cache=False).assets
    assert back.position == pytest.approx((2.5, 3.0, 1.0), abs=1e-6)


def test_assets_are_never_written_over_the_model_itself(demo_ifc):
    with pytest.raises(BimnavError, match="into a copy"):
        write_assets(demo_ifc, demo_ifc, [Asset("A9", "x", None, None, (1.0, 1.0, 1.0))])


def test_an_asset_in_no_space_or_storey_of_the_model_is_refused_by_name(demo_ifc, tmp_path):
    with pytest.raises(BimnavError, match="asset A9: no space or storey 'nowhere'"):
        write_assets(demo_ifc, tmp_path / "copy.ifc", [Asset("A9", "x", None, "nowhere", (1.0, 1.0, 1.0))])
    assert not (tmp_path / "copy.ifc").exists()


def test_a_model_without_assets_reads_none(demo_building):
    assert demo_building.assets == ()
