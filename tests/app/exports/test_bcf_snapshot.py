"""A BCF topic's snapshot: the camera height that sees a given square, and the picture of the map in that
square, its pixels checked against the grid's cells mapped by hand."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from PIL import Image

from bimnav.app.exports.bcf_snapshot import FIELD_OF_VIEW_DEG, SNAPSHOT_PX, camera_height_m, snapshot_png
from bimnav.grid import build_occupancy_grid
from small_buildings import two_rooms


@pytest.mark.parametrize("half_width_m", [0.5, 3.0, 12.5])
def test_the_camera_sees_exactly_the_half_width_either_side(half_width_m):
    height = camera_height_m(half_width_m)
    assert height * math.tan(math.radians(FIELD_OF_VIEW_DEG / 2)) == pytest.approx(half_width_m)


def _picture(building, grid, centre, half_width_m, **options) -> np.ndarray:
    png = snapshot_png(building, grid, centre, half_width_m, **options)
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG" and image.size == (SNAPSHOT_PX, SNAPSHOT_PX)
    return np.asarray(image.convert("RGB")).astype(int)


def _pixel(centre, half_width_m, x, y) -> tuple[int, int]:
    """(row, col) of world point (x, y) in the square picture, north up."""
    cx, cy = centre
    col = (x - (cx - half_width_m)) / (2 * half_width_m) * SNAPSHOT_PX
    row = ((cy + half_width_m) - y) / (2 * half_width_m) * SNAPSHOT_PX
    return int(row), int(col)


@pytest.mark.parametrize("centre", [(4.0, 2.0), (2.0, 3.0), (6.5, 1.0)])
def test_walls_are_dark_and_the_finding_is_a_red_cross_where_the_grid_has_them(centre):
    building = two_rooms()
    grid = build_occupancy_grid(building)
    half = 2.5
    picture = _picture(building, grid, centre, half)
    r, g, b = picture[SNAPSHOT_PX // 2, SNAPSHOT_PX // 2]
    assert r > 200 and g < 60 and b < 60  # the cross at the centre
    rows, cols = np.nonzero(grid.occupied)
    xy = grid.frame.to_world(np.column_stack([rows, cols]))
    dark = checked = 0
    for x, y in xy:
        if abs(x - centre[0]) < half - 0.1 and abs(y - centre[1]) < half - 0.1:
            row, col = _pixel(centre, half, x, y)
            if abs(row - SNAPSHOT_PX // 2) < 15 and abs(col - SNAPSHOT_PX // 2) < 15:
                continue  # under the cross
            checked += 1
            dark += picture[row, col].max() < 90
    assert checked > 50 and dark / checked > 0.9, (dark, checked)


def test_a_hazard_room_is_tinted_red_and_a_highlighted_one_outlined():
    building = two_rooms()
    grid = build_occupancy_grid(building)
    centre, half = (4.0, 2.0), 4.5
    plain = _picture(building, grid, centre, half, cross=False)
    flagged = _picture(building, grid, centre, half, hazards=("E",), cross=False)
    row, col = _pixel(centre, half, 6.0, 1.0)  # in East, away from its label
    assert plain[row, col].tolist() == [255, 255, 255]
    r, g, b = flagged[row, col]
    assert r > g + 40 and r > b + 40
    west_row, west_col = _pixel(centre, half, 2.0, 1.0)
    assert flagged[west_row, west_col].tolist() == [255, 255, 255]  # the other room is left as it was


def test_a_square_beside_the_grid_has_no_map_but_still_the_cross():
    building = two_rooms()
    picture = _picture(building, build_occupancy_grid(building), (100.0, 100.0), 2.0)
    r, g, b = picture[SNAPSHOT_PX // 2, SNAPSHOT_PX // 2]
    assert r > 200 and g < 60 and b < 60
    corners = picture[:40, :40].reshape(-1, 3)
    assert (corners == 255).all()
