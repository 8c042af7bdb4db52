"""The test-room survey's pieces: the laps' path, and the beacons located from what was heard, on
ranges made from known positions (the oracle: the positions and the bias they were made with)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.experiments.uwb_room import LOOP, locate_test_room, loop_path


def test_the_laps_follow_the_loop_s_corners_in_small_steps_and_close():
    path = loop_path(2, step_m=0.05)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert steps.max() <= 0.05 + 1e-9 and steps.min() > 0
    perimeter = sum(math.dist(a, b) for a, b in zip(LOOP, LOOP[1:] + LOOP[:1]))
    assert steps.sum() == pytest.approx(2 * perimeter)
    assert tuple(path[0]) == LOOP[0] == tuple(path[-1])
    for corner in LOOP:  # every corner is on the path
        assert np.min(np.linalg.norm(path - corner, axis=1)) < 1e-9


def _heard(truth: dict, bias_m: float, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Per beacon, N×4 (the tag's x, y, z and the range) along three laps, the ranges true + bias + 2 cm noise."""
    path = loop_path(3, step_m=0.05)
    out = {}
    for beacon, position in truth.items():
        tag = np.column_stack([path, np.full(len(path), 0.3)])
        ranges = np.linalg.norm(tag - position, axis=1) + bias_m + rng.normal(0.0, 0.02, len(path))
        out[beacon] = np.column_stack([tag, ranges])
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_beacons_are_located_from_ranges_made_at_their_known_positions(demo_building, seed):
    truth = {"A1": (7.0, 3.5, 1.2), "A2": (9.0, 5.5, 0.8), "A3": (11.5, 7.5, 1.5), "A4": (13.0, 4.0, 1.0)}
    bias = 0.2 + 0.05 * seed
    found = locate_test_room(demo_building, _heard(truth, bias, np.random.default_rng(seed)), truth, detections=3)
    assert found["calibration_beacon"] == "A2" and found["bias_m"] == pytest.approx(bias, abs=0.01)
    located = [b for b in found["beacons"] if b["found"]]
    assert {b["id"] for b in located} == {"A1", "A3", "A4"}  # A2 calibrates, the others are located
    for b in located:
        assert b["detections"] <= 3 and b["error_m"]["mean"] < 0.1, b["id"]
        assert math.dist(b["mean_estimate"], truth[b["id"]][:2]) < 0.1
    assert found["mean_error_x_m"] < 0.1 and found["paper"] == {"mean_error_x_m": 0.119, "mean_error_y_m": 0.115}
