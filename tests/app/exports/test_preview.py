"""``preview.png``: where the picture changes when a room is flagged as a hazard, or a route is drawn,
is where that room, or that route, lies on the floor."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from bimnav.app.exports.preview import write_preview
from bimnav.grid import build_occupancy_grid
from small_buildings import two_rooms


def _pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _changed_box(a: np.ndarray, b: np.ndarray) -> tuple[int, int, int, int]:
    rows, cols = np.nonzero(np.abs(a - b).sum(axis=2) > 30)
    return rows.min(), rows.max(), cols.min(), cols.max()


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    building = two_rooms()
    grid = build_occupancy_grid(building)
    folder = tmp_path_factory.mktemp("preview")
    path = write_preview(folder / "plain.png", building, grid)
    assert path == folder / "plain.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return building, grid, folder, _pixels(path)


@pytest.mark.parametrize(("room", "side"), [("W", "left"), ("E", "right")])
def test_a_hazard_changes_the_picture_over_its_room_only(plain, room, side):
    building, grid, folder, before = plain
    after = _pixels(write_preview(folder / f"{room}.png", building, grid, hazards=(room,)))
    top, bottom, left, right = _changed_box(before, after)
    other = next(s for s in building.spaces if s.id != room)
    other_box = _changed_box(before, _pixels(write_preview(folder / f"{other.id}.png", building, grid,
                                                           hazards=(other.id,))))
    # the two rooms are 3.8 m squares side by side: the changed boxes are as tall as wide, level, apart
    assert (right - left) == pytest.approx(bottom - top, rel=0.15)
    assert (top, bottom) == pytest.approx(other_box[:2], abs=3)
    assert (right < other_box[2]) == (side == "left")


def test_a_route_is_drawn_in_gold_along_its_points(plain):
    building, grid, folder, before = plain
    route = np.array([[2.0, 2.0], [6.0, 2.0]])  # a straight line through the door, at y = 2
    after = _pixels(write_preview(folder / "route.png", building, grid, route_xy=route))
    gold = (np.abs(after - [255, 215, 0]).sum(axis=2) < 60)
    assert not (np.abs(before - [255, 215, 0]).sum(axis=2) < 60).any()
    rows, cols = np.nonzero(gold)
    assert rows.max() - rows.min() < 10  # a horizontal line
    west, east = _changed_box(before, _pixels(write_preview(folder / "w.png", building, grid, hazards=("W",)))), \
        _changed_box(before, _pixels(write_preview(folder / "e.png", building, grid, hazards=("E",))))
    assert west[0] < rows.mean() < west[1]  # at the rooms' mid-height
    assert west[2] < cols.min() < west[3] and east[2] < cols.max() < east[3]  # from inside West to inside East
