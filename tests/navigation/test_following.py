"""The collision monitor's choice of command (navigation.following.monitored) on scans built by hand."""

from __future__ import annotations

import numpy as np

from bimnav.geometry.messages import LaserScan
from bimnav.navigation import ControllerConfig
from bimnav.navigation.following import CREEP_MPS, monitored

CONFIG = ControllerConfig()  # the Jackal: 0.51 × 0.43 m


def _points(points) -> LaserScan:
    xy = np.array(points, dtype=float)
    return LaserScan(0.0, np.arctan2(xy[:, 1], xy[:, 0]), np.hypot(xy[:, 0], xy[:, 1]), 0.1, 30.0)


def test_nothing_near_the_command_goes_as_asked():
    far = _points([(3.0, y) for y in np.linspace(-1, 1, 21)])
    assert monitored(far, 0.5, 0.3, CONFIG) == (0.5, 0.3, False)
    assert monitored(None, 0.5, 0.3, CONFIG) == (0.5, 0.3, False)


def test_a_robot_that_may_not_turn_on_the_spot_pulls_out_away_from_what_is_near():
    # a block 2 cm behind the rear: the turn on the spot the pursuit asks for swings a corner into it,
    # so the robot creeps straight on (away from the block), going on
    block = _points([(-(0.255 + 0.02), y) for y in np.linspace(-0.4, 0.4, 81)])
    assert monitored(block, 0.0, 1.2, CONFIG) == (CREEP_MPS, 0.0, False)
    # a wall 3 cm before its front and a block beside it: it backs out instead
    ahead = _points([(0.255 + 0.03, y) for y in np.linspace(-0.6, 0.6, 121)]
                    + [(x, 0.215 + 0.02) for x in np.linspace(-0.1, 0.25, 36)])
    assert monitored(ahead, 0.0, -1.2, CONFIG) == (-CREEP_MPS, 0.0, False)


def test_boxed_in_on_every_side_the_robot_stands():
    box = _points([(x, s * (0.215 + 0.02)) for x in np.linspace(-0.27, 0.27, 55) for s in (-1, 1)]
                  + [(s * (0.255 + 0.02), y) for y in np.linspace(-0.23, 0.23, 47) for s in (-1, 1)])
    assert monitored(box, 0.4, 0.5, CONFIG) == (0.0, 0.0, True)
