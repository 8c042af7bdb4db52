"""``bimnav bcf``: the site state's findings as a BCF 3.0 file, read back three ways: every XML part
against buildingSMART's official BCF-XML 3.0 schemas (:mod:`bcf_schemas`), the zip read by hand with
xml.etree, and IfcOpenShell's bcf-client."""

from __future__ import annotations

import io
import json
import math
import xml.etree.ElementTree as ET
import zipfile

import ifcopenshell
import pytest
from bcf_schemas import PARTS, validate_bcf
from PIL import Image
from shapely.geometry import Point, box

from bimnav.app.exports.bcf_snapshot import FIELD_OF_VIEW_DEG, SNAPSHOT_PX
from bimnav.navigation import Site, SiteStore
from bimnav.navigation.deviation_record import WALL_NOT_BUILT, Deviation
from conftest import bimnav_cli

xmlschema = pytest.importorskip("xmlschema")
bcf_v3 = pytest.importorskip("bcf.v3.bcfxml")

WALL_ID = "1VDVhH$6fNkQ8dpTZ2dS2b"  # W-B202-B203's GlobalId in the demo file (derived from its name)


@pytest.fixture(scope="module")
def survey(demo_ifc, demo_building, tmp_path_factory):
    """A site state with a hazard, two scanned rooms, an asset and a newly seen element, and the BCF that
    `bimnav bcf` wrote of it."""
    where = tmp_path_factory.mktemp("bcf")
    rooms = {s.long_name: s for s in demo_building.spaces}
    site = Site(demo_building, store=SiteStore(where / "site.db"))
    site.set_hazard("SALLE D'ESSAI")
    site.mark_scanned(rooms["CORRIDOR OUEST"].id, 12.0)
    site.mark_scanned(rooms["HALL CENTRAL"].id, 30.0)
    site.record_asset("beacon-7", 16.2, 9.8, 0.4, std_x_m=0.12, std_y_m=0.08, space_id=rooms["HALL CENTRAL"].id,
                      detections=9, when_s=41.0)
    site.record_new_element("new-1", box(16.7, 22.2, 17.3, 22.8), storey=rooms["CORRIDOR NORD"].storey, scans=30,
                            poses=6, points=400, first_s=50.0, last_s=58.0)
    wall = next(w for w in demo_building.walls if w.name == "W-B202-B203")
    site.record_deviation(Deviation(
        f"wall_not_built:{wall.id}", WALL_NOT_BUILT, wall.storey, wall.id,
        (wall.id, rooms["BUREAU 202"].id, rooms["BUREAU 203"].id), wall.footprint.wkt, 18.0, 17.0, 0.82,
        {"points": [[18.0, 16.0], [18.0, 18.0]], "poses": [[15.0, 17.0, 0.0]], "scans": 45, "beams_through": 4180},
        60.0, 70.0, "W-B202-B203: the lidar saw through it in 45 scans"))
    site.close()
    out = bimnav_cli("bcf", demo_ifc, "--state", where / "site.db", "-o", where / "findings.bcf", "--json")
    assert out.returncode == 0, out.stderr
    return where / "findings.bcf", json.loads(out.stdout), rooms


def expected_topics(rooms) -> dict[str, tuple[list[str], tuple[float, float] | None]]:
    """Title → (the GlobalIds it concerns, the point below its camera where that is known in advance)."""
    expected = {"Asset beacon-7 located in HALL CENTRAL": ([rooms["HALL CENTRAL"].id], (16.2, 9.8)),
                "Construction zone: SALLE D'ESSAI": ([rooms["SALLE D'ESSAI"].id], None),
                "Element not in the model in CORRIDOR NORD (new-1)": ([rooms["CORRIDOR NORD"].id], (17.0, 22.5)),
                "Wall not built: W-B202-B203": ([WALL_ID, rooms["BUREAU 202"].id, rooms["BUREAU 203"].id], (18.0, 17.0))}
    for name, space in rooms.items():
        if name not in ("CORRIDOR OUEST", "HALL CENTRAL"):
            expected[f"Unscanned room: {name}"] = ([space.id], None)
    return expected


def test_every_xml_part_is_valid_against_the_official_bcf_3_schemas(survey):
    path, _, _ = survey
    assert validate_bcf(path) == set(PARTS.values())


def test_each_topic_names_its_global_ids_and_looks_down_on_its_finding(survey, demo_ifc, demo_building):
    """Read by hand: the topics are those of the site state, each viewpoint selects the IfcSpace the
    finding concerns (checked in the IFC file itself) and its camera looks straight down on it, high
    enough to see the whole room."""
    path, printed, rooms = survey
    expected = expected_topics(rooms)
    model = ifcopenshell.open(str(demo_ifc))
    by_id = {s.id: s for s in rooms.values()}
    seen = {}
    with zipfile.ZipFile(path) as bcf:
        for name in (n for n in bcf.namelist() if n.endswith("/markup.bcf")):
            folder = name.rsplit("/", 1)[0]
            topic = ET.fromstring(bcf.read(name)).find("Topic")
            assert topic.get("Guid") == folder and topic.get("TopicStatus") == "Open"
            viewpoints = topic.findall("Viewpoints/ViewPoint")
            assert len(viewpoints) == 1
            visinfo = ET.fromstring(bcf.read(f"{folder}/{viewpoints[0].findtext('Viewpoint')}"))
            ids = [c.get("IfcGuid") for c in visinfo.findall("Components/Selection/Component")]
            camera = visinfo.find("PerspectiveCamera")
            at = [float(camera.findtext(f"CameraViewPoint/{axis}")) for axis in "XYZ"]
            assert [float(camera.findtext(f"CameraDirection/{axis}")) for axis in "XYZ"] == [0.0, 0.0, -1.0]
            assert float(camera.findtext("FieldOfView")) == FIELD_OF_VIEW_DEG
            snapshot = Image.open(io.BytesIO(bcf.read(f"{folder}/{viewpoints[0].findtext('Snapshot')}")))
            assert snapshot.format == "PNG" and snapshot.size == (SNAPSHOT_PX, SNAPSHOT_PX)
            seen[topic.findtext("Title")] = (ids, at, topic.findtext("Description"))
    assert set(seen) == set(expected)
    assert [t["title"] for t in printed["topics"]] and {t["title"] for t in printed["topics"]} == set(expected)
    for title, (ids, at, description) in seen.items():
        global_ids, point = expected[title]
        assert ids == global_ids
        if title.startswith("Wall not built"):  # the wall itself, then the rooms either side
            assert model.by_guid(ids[0]).is_a("IfcWall") and model.by_guid(ids[0]).Name == "W-B202-B203"
            assert at[:2] == pytest.approx(point) and "45 scans" in description and "confidence 0.82" in description
            continue
        global_id = global_ids[0]
        assert model.by_guid(global_id).is_a("IfcSpace")
        space = by_id[global_id]
        if point is not None:
            assert at[:2] == pytest.approx(point)
            assert "9 UWB detections" in description or "30 scans, from 6 robot poses" in description
        else:
            assert space.footprint.contains(Point(at[0], at[1]))
            x0, y0, x1, y1 = space.footprint.bounds
            floor_m = next(s.elevation_m for s in demo_building.storeys if s.id == space.storey)
            seen_half_width = (at[2] - floor_m) * math.tan(math.radians(FIELD_OF_VIEW_DEG / 2))
            assert seen_half_width >= max(at[0] - x0, x1 - at[0], at[1] - y0, y1 - at[1]) - 1e-6


def test_bcf_client_reads_back_topics_global_ids_viewpoints_and_snapshots(survey):
    path, _, rooms = survey
    expected = expected_topics(rooms)
    read = bcf_v3.BcfXml.load(path)
    assert read.version.version_id == "3.0"
    titles = {}
    for topic in read.topics.values():
        (viewpoint,) = topic.viewpoints.values()
        titles[topic.topic.title] = viewpoint.get_selected_guids()
        assert viewpoint.snapshot.startswith(b"\x89PNG")
        camera = viewpoint.visualization_info.perspective_camera
        assert camera.camera_view_point.z > 0 and camera.camera_up_vector.y == 1.0
    assert titles == {title: global_ids for title, (global_ids, _) in expected.items()}


@pytest.mark.parametrize("topic_type", ["Located asset", "Element not in the model", "As-built deviation"])
def test_the_snapshot_of_a_point_finding_marks_it_at_the_centre(survey, topic_type):
    path, _, _ = survey
    with zipfile.ZipFile(path) as bcf:
        folder = next(n.rsplit("/", 1)[0] for n in bcf.namelist()
                      if n.endswith("markup.bcf") and f'TopicType="{topic_type}"'.encode() in bcf.read(n))
        image = Image.open(io.BytesIO(bcf.read(f"{folder}/snapshot.png"))).convert("RGB")
    r, g, b = image.getpixel((SNAPSHOT_PX // 2, SNAPSHOT_PX // 2))
    assert r > 200 and g < 60 and b < 60  # the red cross


