"""``bimnav report``: the survey as an HTML page a browser opens without bimnav. The oracle is the site
state the test wrote: each room's colour in the coverage plan (green covered, grey not), the deviation's
GlobalIds and evidence on the page, every picture a PNG beside the page, nothing fetched from elsewhere."""

from __future__ import annotations

import json
from html.parser import HTMLParser

from PIL import Image
from shapely.geometry import box

from bimnav.app.exports.survey_report import world_to_pixel
from bimnav.navigation import Site, SiteStore
from bimnav.navigation.deviation_record import WALL_NOT_BUILT, Deviation
from conftest import bimnav_cli


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.scripts, self.text = [], [], 0, []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs["src"])
        if tag in ("a", "link"):
            self.links.append(attrs.get("href", ""))
        self.scripts += tag == "script"

    def handle_data(self, data):
        self.text.append(data)


def test_the_report_shows_coverage_per_room_deviations_and_assets(demo_ifc, demo_building, tmp_path):
    rooms = {s.long_name: s for s in demo_building.spaces}
    covered = ("CORRIDOR OUEST", "HALL CENTRAL", "BUREAU 202")
    wall = next(w for w in demo_building.walls if w.name == "W-B202-B203")
    site = Site(demo_building, store=SiteStore(tmp_path / "site.db"))
    for name in covered:
        site.mark_scanned(rooms[name].id, 12.0)
    site.record_asset("beacon-7", 16.2, 9.8, 0.4, std_x_m=0.12, std_y_m=0.08, space_id=rooms["HALL CENTRAL"].id,
                      detections=9, when_s=41.0)
    site.record_new_element("new-1", box(16.7, 22.2, 17.3, 22.8), storey=wall.storey, scans=30, poses=6, points=400,
                            first_s=50.0, last_s=58.0)
    site.record_deviation(Deviation(f"{WALL_NOT_BUILT}:{wall.id}", WALL_NOT_BUILT, wall.storey, wall.id,
                                    (wall.id, rooms["BUREAU 202"].id, rooms["BUREAU 203"].id), wall.footprint.wkt,
                                    18.0, 17.0, 0.82, {"scans": 45, "poses": [[15.0, 17.0, 0.0]]}, 60.0, 70.0,
                                    "W-B202-B203: the lidar saw through it in 45 scans"))
    grid = site.grid()
    site.close()
    out = bimnav_cli("report", demo_ifc, "--state", tmp_path / "site.db", "-o", tmp_path / "report", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) | {"page": None} == {"page": None, "deviations": 1, "new_elements": 1, "assets": 1}
    page = Page()
    page.feed((tmp_path / "report" / "index.html").read_text(encoding="utf-8"))
    text = " ".join(page.text)
    assert page.scripts == 0 and not [link for link in page.links if "://" in link]  # nothing from elsewhere
    assert page.images and all(Image.open(tmp_path / "report" / src).format == "PNG" for src in page.images)
    assert all(g in text for g in (wall.id, rooms["BUREAU 202"].id)) and "Confidence 0.82" in text
    assert "Wall not built: W-B202-B203" in text and "beacon-7" in text and "HALL CENTRAL" in text
    coverage = Image.open(tmp_path / "report" / "coverage-1.png").convert("RGB")
    for name, space in rooms.items():
        r, g, b = coverage.getpixel(world_to_pixel(grid, *space.interior_point))
        if name in covered:
            assert g > r + 40 and g > b + 40, (name, (r, g, b))  # green
        else:
            assert abs(r - g) < 10 and abs(g - b) < 10 and 150 < r < 230, (name, (r, g, b))  # grey


