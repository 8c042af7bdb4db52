"""Stepping aside: the spot found is free, clear of the other's path by what was asked (checked point
by point), and reached by a free path; none is found where there is no room."""

from __future__ import annotations

import numpy as np

from bimnav.navigation import Site
from bimnav.navigation.cascade import PlanningGrid
from bimnav.navigation.make_way import aside
from small_buildings import two_rooms


def _planning() -> PlanningGrid:
    site = Site(two_rooms())
    return PlanningGrid.from_grid(site.grid("L0"), radius_m=site.robot.inscribed_radius_m)


def test_the_spot_aside_is_clear_of_the_others_path_and_reached_on_free_cells():
    planning = _planning()
    other = np.column_stack([np.linspace(0.5, 7.5, 141), np.full(141, 2.0)])  # along the rooms' middle
    path = aside(planning, (2.0, 2.0), other, clear_m=0.9, within_m=3.0, margin_m=0.2)
    assert path is not None
    assert np.isfinite(planning.costs[path.cells[:, 0], path.cells[:, 1]]).all()
    end = path.points[-1]
    assert np.min(np.hypot(other[:, 0] - end[0], other[:, 1] - end[1])) >= 1.1 - 0.05  # clear_m + margin_m
    assert np.hypot(end[0] - 2.0, end[1] - 2.0) <= 3.0
    # the nearest such spot: 1.1 m to the side, not further
    assert abs(abs(end[1] - 2.0) - 1.1) < 0.1


def test_no_spot_aside_within_reach_is_none():
    planning = _planning()
    other = np.column_stack([np.linspace(0.5, 7.5, 141), np.full(141, 2.0)])
    assert aside(planning, (2.0, 2.0), other, clear_m=0.9, within_m=0.5) is None
    assert aside(planning, (2.0, 2.0), other, clear_m=2.5, within_m=3.0) is None  # the rooms are 3.8 m deep
