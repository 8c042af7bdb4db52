"""The changes page: a row per change, and a plan where each change is drawn in its status's colour at
its place (the plan's pixels read back)."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from bimnav.app.exports.changes_report import COLOURS, write_changes_report
from bimnav.app.services.changes import Change
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building


def test_each_change_is_a_row_and_drawn_in_its_colour(tmp_path):
    building = load_building(write_demo_building(tmp_path / "demo.ifc"))
    spaces = [s for s in building.spaces if s.storey == building.storeys[0].id]
    room = spaces[0]
    x, y = room.interior_point
    square = f"POLYGON (({x - 0.5} {y - 0.5}, {x + 0.5} {y - 0.5}, {x + 0.5} {y + 0.5}, {x - 0.5} {y + 0.5}, " \
             f"{x - 0.5} {y - 0.5}))"
    changes = [Change("extra_partition", "new", footprint_wkt=square),
               Change("room_not_seen", "still", room=room.id, evidence={"coverage": 0.2})]
    page = write_changes_report(building, {"run": 1}, {"run": 2}, changes, tmp_path / "out")
    text = page.read_text()
    assert text.count("<tr class=") == 2 and room.label in text and "run 1 to run 2" in text
    picture = np.asarray(Image.open(io.BytesIO((tmp_path / "out" / "changes-0.png").read_bytes())).convert("RGB"))
    red = np.array(COLOURS["new"]) * 255
    close = np.abs(picture.astype(float) - (red * 0.5 + 255 * 0.5)).sum(axis=2) < 40  # half-transparent fill
    assert close.sum() > 100  # the square's fill, some 20 × 20 pixels at 20 px/m
