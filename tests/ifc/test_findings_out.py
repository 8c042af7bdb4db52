"""The IFC write-back of a survey's findings (``bimnav bcf … --write-ifc COPY.ifc``): read back with
IfcOpenShell, the copy holds a proxy per newly seen element and per partition the model lacks, and a
deviation property set on the wall not built; the user's file is byte for byte what it was."""

from __future__ import annotations

import hashlib

import ifcopenshell
import ifcopenshell.util.element
from shapely.geometry import box

from bimnav.navigation import Site, SiteStore
from bimnav.navigation.deviation_record import EXTRA_PARTITION, WALL_NOT_BUILT, Deviation
from conftest import bimnav_cli


def test_the_copy_gains_the_deviations_and_new_elements_and_the_original_is_untouched(demo_ifc, demo_building,
                                                                                       tmp_path):
    rooms = {s.long_name: s for s in demo_building.spaces}
    wall = next(w for w in demo_building.walls if w.name == "W-B202-B203")
    site = Site(demo_building, store=SiteStore(tmp_path / "site.db"))
    site.record_new_element("new-1", box(16.7, 22.2, 17.3, 22.8), storey=wall.storey, scans=30, poses=6, points=400,
                            first_s=50.0, last_s=58.0)
    site.record_deviation(Deviation(f"{WALL_NOT_BUILT}:{wall.id}", WALL_NOT_BUILT, wall.storey, wall.id, (wall.id,),
                                    wall.footprint.wkt, 18.0, 17.0, 0.82, {"scans": 45}, 60.0, 70.0, "seen through"))
    site.record_deviation(Deviation(f"{EXTRA_PARTITION}:new-2", EXTRA_PARTITION, wall.storey, None,
                                    (rooms["HALL CENTRAL"].id,), box(21.9, 8.2, 22.1, 12.8).wkt, 22.0, 10.5, 1.0,
                                    {"scans": 25, "elements": ["new-2"]}, 61.0, 71.0, "a partition 4.6 m long"))
    site.close()
    before = hashlib.sha256(demo_ifc.read_bytes()).hexdigest()
    out = bimnav_cli("bcf", demo_ifc, "--state", tmp_path / "site.db", "-o", tmp_path / "f.bcf", "--write-ifc",
                     tmp_path / "copy.ifc")
    assert out.returncode == 0, out.stderr
    assert hashlib.sha256(demo_ifc.read_bytes()).hexdigest() == before
    copy = ifcopenshell.open(str(tmp_path / "copy.ifc"))
    psets = ifcopenshell.util.element.get_psets(copy.by_guid(wall.id))
    assert psets["BIMNAV_Deviation"]["Kind"] == WALL_NOT_BUILT and psets["BIMNAV_Deviation"]["Confidence"] == 0.82
    proxies = {p.Name: p for p in copy.by_type("IfcBuildingElementProxy")}
    element = ifcopenshell.util.element.get_psets(proxies["new-1"])["BIMNAV_NewElement"]
    assert element["Scans"] == 30 and element["Poses"] == 6
    assert ifcopenshell.util.element.get_container(proxies["new-1"]).LongName == "CORRIDOR NORD"
    partition = proxies[f"{EXTRA_PARTITION}:new-2"]
    assert ifcopenshell.util.element.get_psets(partition)["BIMNAV_Deviation"]["Kind"] == EXTRA_PARTITION
    assert ifcopenshell.util.element.get_container(partition).LongName == "HALL CENTRAL"
    assert partition.Representation is not None
    original = ifcopenshell.open(str(demo_ifc))
    assert not original.by_type("IfcBuildingElementProxy") or all(
        "BIMNAV_Deviation" not in ifcopenshell.util.element.get_psets(p) for p in original.by_type("IfcBuildingElementProxy"))


def test_writing_the_findings_over_the_model_itself_is_refused(demo_ifc, tmp_path):
    SiteStore(tmp_path / "site.db").close()
    out = bimnav_cli("bcf", demo_ifc, "--state", tmp_path / "site.db", "-o", tmp_path / "f.bcf", "--write-ifc",
                     demo_ifc)
    assert out.returncode == 2 and "into a copy" in out.stderr and "Traceback" not in out.stderr
