"""Sensor messages are frozen values; the depth camera's nearest range is the smallest it reads."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bimnav.geometry.messages import ImuReading, LaserScan, ObstacleView, Odometry, UwbRange


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_nearest_obstacle_is_the_smallest_range_in_view(seed):
    rng = np.random.default_rng(seed)
    ranges = rng.uniform(0.2, 8.0, size=int(rng.integers(1, 60)))
    ranges[rng.random(ranges.size) < 0.2] = np.inf  # beams that saw nothing
    view = ObstacleView(1.0, np.linspace(-0.5, 0.5, ranges.size), ranges)
    assert view.nearest_m == sorted(ranges.tolist())[0]
    assert isinstance(view.nearest_m, float)


def test_a_view_with_no_beam_or_no_return_sees_nothing_near():
    assert ObstacleView(0.0, np.array([]), np.array([])).nearest_m == float("inf")
    assert ObstacleView(0.0, np.zeros(3), np.full(3, np.inf)).nearest_m == float("inf")


@pytest.mark.parametrize("message", [
    LaserScan(0.1, np.zeros(2), np.ones(2), 0.1, 30.0),
    Odometry(0.1, 1.0, 2.0, 0.5, 0.3, 0.0),
    ImuReading(0.1, 0.02),
    UwbRange(0.1, "A1", 4.2, 1.0, 2.0, 0.78),
    ObstacleView(0.1, np.zeros(2), np.ones(2)),
], ids=lambda m: type(m).__name__)
def test_a_message_is_a_value_nobody_changes_after_it_is_sent(message):
    with pytest.raises(dataclasses.FrozenInstanceError):
        message.time_s = 2.0  # type: ignore[misc]
    assert dataclasses.replace(message, time_s=2.0).time_s == 2.0 and message.time_s == 0.1
