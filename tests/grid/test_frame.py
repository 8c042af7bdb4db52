"""GridFrame: world points and cells, checked by hand-placed cells and against plain floor division."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.errors import GridError
from bimnav.grid import build_occupancy_grid
from bimnav.grid.frame import GridFrame


@pytest.fixture(scope="module")
def grid(demo_building):
    return build_occupancy_grid(demo_building)


FRAME = GridFrame(origin_x_m=-1.0, origin_y_m=2.0, resolution_m=0.5, rows=4, cols=6)


def test_world_and_cells_convert_both_ways(grid):
    points = np.array([[2.0, 12.0], [36.0, 1.5], [41.9, 23.9]])
    back = grid.frame.to_world(grid.frame.to_cells(points))
    assert np.abs(back - points).max() <= grid.frame.resolution_m / 2 + 1e-9
    with pytest.raises(GridError, match="outside"):
        grid.frame.check(grid.frame.to_cell(500.0, 0.0), "goal")


def test_a_cell_holds_the_points_of_its_square_row_from_y_col_from_x():
    # cell (1, 2) spans x in [0.0, 0.5), y in [2.5, 3.0): its corners and centre, by hand
    assert FRAME.to_cell(0.0, 2.5) == (1, 2)
    assert FRAME.to_cell(0.49, 2.99) == (1, 2)
    assert FRAME.to_cell(0.5, 2.5) == (1, 3) and FRAME.to_cell(0.0, 3.0) == (2, 2)
    assert FRAME.to_world([(1, 2)]).tolist() == [[0.25, 2.75]]
    assert FRAME.bounds == (-1.0, 2.0, 2.0, 4.0) and FRAME.shape == (4, 6)


@pytest.mark.parametrize("seed", range(5))
def test_to_cell_and_to_cells_agree_with_floor_division_inside_the_grid(seed):
    rng = np.random.default_rng(seed)
    frame = GridFrame(float(rng.uniform(-50, 50)), float(rng.uniform(-50, 50)), float(rng.choice([0.05, 0.1, 0.25])),
                      int(rng.integers(5, 300)), int(rng.integers(5, 300)))
    x0, y0, x1, y1 = frame.bounds
    points = np.column_stack((rng.uniform(x0, x1, 500), rng.uniform(y0, y1, 500)))
    cells = frame.to_cells(points)
    expected = [(math.floor((y - frame.origin_y_m) / frame.resolution_m),
                 math.floor((x - frame.origin_x_m) / frame.resolution_m)) for x, y in points.tolist()]
    assert [tuple(c) for c in cells.tolist()] == expected
    assert [frame.to_cell(x, y) for x, y in points.tolist()] == expected
    assert frame.inside(cells).all()
    centres = frame.to_world(cells)
    assert np.abs(centres - points).max() <= frame.resolution_m / 2 + 1e-9


def test_points_far_outside_or_not_numbers_give_a_cell_just_outside_never_wrapped():
    assert FRAME.to_cell(100.0, 0.0) == (-1, 6)
    assert FRAME.to_cell(-1e9, 1e9) == (4, -1)
    assert FRAME.to_cell(math.nan, math.inf) == (-1, -1)
    for cell in [(-1, 6), (4, -1), (-1, -1), (0, 6), (4, 0)]:
        assert not FRAME.contains(cell)
        with pytest.raises(GridError, match="outside the 4×6 grid"):
            FRAME.check(cell, "start")
    corners = np.array([[0, 0], [3, 5], [-1, 0], [0, -1], [4, 5], [3, 6]])
    assert FRAME.inside(corners).tolist() == [True, True, False, False, False, False]
    FRAME.check((3, 5), "goal")  # the last cell is inside: no error
