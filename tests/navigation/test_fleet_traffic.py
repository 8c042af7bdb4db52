"""Which of a floor's doors are passages for one robot, and the traffic policy's own checks."""

from __future__ import annotations

import pytest

from bimnav.errors import BimnavError
from bimnav.navigation import Site
from bimnav.navigation.fleet_traffic import TrafficConfig, floor_passages
from small_buildings import two_rooms


@pytest.mark.parametrize(("door_width_m", "passage"), [(0.9, True), (2.5, False)])
def test_a_door_narrower_than_two_robots_is_a_passage_and_a_wide_one_is_not(door_width_m, passage):
    building = two_rooms(door_width_m=door_width_m)
    site = Site(building)
    grid = site.grid("L0")
    config = TrafficConfig()
    assert config.passing_width_m(site.robot) == pytest.approx(4.5 * 0.43)
    labels = floor_passages(grid, site.robot, config, building.doors)
    r, c = grid.frame.to_cell(4.0, 2.0)
    assert bool(labels[r, c]) == passage
    # the rooms' middles are no passage either way
    assert labels[grid.frame.to_cell(2.0, 2.0)] == labels[grid.frame.to_cell(6.0, 2.0)] == 0
    if passage:  # grown by the buffer: at least half a metre into each room, one passage through the door
        assert labels[grid.frame.to_cell(3.9 - 0.45, 2.0)] == labels[grid.frame.to_cell(4.1 + 0.45, 2.0)] == labels[r, c]
        assert labels[grid.frame.to_cell(4.1 + 1.5, 2.0)] == 0


def test_a_policy_that_would_have_a_robot_wait_while_it_holds_a_passage_is_refused():
    with pytest.raises(BimnavError, match="must exceed reserve_ahead_m"):
        TrafficConfig(reserve_ahead_m=3.0, join_within_m=2.0)
