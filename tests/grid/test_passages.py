"""Which floor is too narrow for two robots: corridors and doors by their width, drawn by hand."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.errors import GridError
from bimnav.grid.passages import narrow_passages

RES = 0.05


def _floor() -> np.ndarray:
    """Two rooms 4 m square (x 0–4 and 6–10 m), joined by a corridor 1.0 m wide (y 1.5–2.5 m), and the
    west room opening north into a hall through a gap 2.6 m wide; walls are what is not free."""
    free = np.zeros((int(8 / RES), int(10 / RES)), bool)
    free[0:80, 0:80] = True         # west room
    free[0:80, 120:200] = True      # east room
    free[30:50, 80:120] = True      # the corridor between them, 1 m wide
    free[84:160, 0:200] = True      # the hall, north of a wall 0.2 m thick
    free[80:84, 14:66] = True       # a gap 2.6 m wide in that wall
    return free


def test_a_corridor_narrower_than_two_robots_is_a_passage_and_rooms_and_a_wide_gap_are_not():
    labels, count = narrow_passages(_floor(), RES, pass_width_m=1.9, robot_radius_m=0.215)
    corridor = labels[40, 100]
    assert corridor > 0
    assert (labels[36:44, 85:115] == corridor).all()   # where a robot can be in it, one passage
    assert labels[40, 40] == labels[40, 160] == 0       # the rooms' middles
    assert labels[82, 40] == 0                           # the gap is wide enough to pass in
    assert labels[120, 100] == 0                         # the hall
    # a passing width under the corridor's: nothing is narrow any more
    assert narrow_passages(_floor(), RES, pass_width_m=0.9, robot_radius_m=0.215)[1] == 0


def test_a_door_opening_given_as_narrow_is_a_passage_grown_by_the_buffer():
    free = _floor()
    door = np.zeros_like(free)
    door[80:84, 14:66] = True  # the wide gap, said to be a door narrower than the passing width
    labels, _ = narrow_passages(free, RES, pass_width_m=1.9, robot_radius_m=0.215, buffer_m=0.5, narrow=door)
    assert labels[82, 40] > 0
    assert labels[84 + 9, 40] == labels[82, 40] and labels[84 + 11, 40] == 0   # 0.5 m into the hall, not 0.55
    assert labels[40, 100] > 0 and labels[40, 100] != labels[82, 40]


@pytest.mark.parametrize("bad", [dict(pass_width_m=0.0), dict(pass_width_m=1.0, buffer_m=-0.1)])
def test_bad_widths_are_refused_with_the_value(bad):
    with pytest.raises(GridError, match="passing width"):
        narrow_passages(_floor(), RES, **bad)
