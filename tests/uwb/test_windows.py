"""Windows, spike gating and detections from streams of ranges, against synthetic paths whose beacon is
known exactly, and the small helpers (spacing, combining, calibrating, the ellipse) against their
definitions worked by hand."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
from rings import BEACON, ring

from bimnav.uwb import DegenerateGeometryError, gate_spikes, locate, windows_of
from bimnav.uwb.windows import calibrate_bias, ellipse, locate_streams


@pytest.mark.parametrize("seed", range(5))
def test_windows_hold_samples_spaced_by_the_minimum_step_in_order(seed):
    rng = np.random.default_rng(seed)
    steps = rng.exponential(0.05, 600)
    turn = np.cumsum(rng.normal(0, 0.3, 600))
    path = np.column_stack([np.cumsum(steps * np.cos(turn)), np.cumsum(steps * np.sin(turn)), np.full(600, 0.5)])
    ranges = np.arange(600, dtype=float)  # each sample's own index, to see which were kept
    windows = windows_of(path, ranges, min_step_m=0.1, size=20)
    kept = [0]  # brute force: walk the samples, keep one at least 0.1 m from the last kept
    for i in range(1, 600):
        if math.dist(path[i, :2], path[kept[-1], :2]) >= 0.1:
            kept.append(i)
    expected = [kept[k:k + 20] for k in range(0, len(kept) - 19, 20)]
    assert [w[1].astype(int).tolist() for w in windows] == expected and len(expected) >= 3
    assert all(np.array_equal(w[0], path[w[1].astype(int)]) for w in windows)


def test_streams_are_windowed_apart_and_fitted_together():
    rng = np.random.default_rng(5)
    one, two = ring(140, radius=1.5), ring(140, radius=2.2, centre=(4.5, 1.8))
    streams = [(tags, np.linalg.norm(tags - BEACON, axis=1) + rng.normal(0, 0.02, len(tags))) for tags in (one, two)]
    both = locate_streams("A1", streams, anchor_z=BEACON[2])
    assert both is not None and math.hypot(both.x_m - 4.0, both.y_m - 1.5) < 0.03
    alone = [locate("A1", tags, ranges, anchor_z=BEACON[2]) for tags, ranges in streams]
    assert both.detections == sum(d.detections for d in alone)  # no window spans the two streams
    assert both.quality == "windows" and both.std_x_m < 0.05


def test_too_few_positions_for_even_the_whole_log_fit_give_none_and_say_why():
    tags = ring(5)
    counts: Counter = Counter()
    assert locate("A1", tags, np.linalg.norm(tags - BEACON, axis=1), anchor_z=BEACON[2], rejected=counts) is None
    assert [reason for reason in counts if reason.startswith("whole log")] and counts["range spike"] == 0


def test_calibrated_bias_is_the_median_range_error():
    rng = np.random.default_rng(4)
    tags = ring(50)
    anchors = np.tile(BEACON, (50, 1))
    errors = rng.normal(0.2, 0.02, 50)
    ranges = np.linalg.norm(tags - BEACON, axis=1) + errors
    assert calibrate_bias(tags, ranges, anchors) == pytest.approx(np.median(errors), abs=1e-12)
    with pytest.raises(DegenerateGeometryError, match="no ranges"):
        calibrate_bias(np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)))


def test_the_ellipse_of_a_covariance_by_hand():
    major, minor, angle = ellipse(np.diag([4.0, 1.0]))
    assert (major, minor) == (2.0, 1.0) and abs(math.sin(angle)) < 1e-12
    c, s = math.cos(0.6), math.sin(0.6)
    rotation = np.array([[c, -s], [s, c]])
    major, minor, angle = ellipse(rotation @ np.diag([9.0, 0.25]) @ rotation.T, sigma=2.0)
    assert major == pytest.approx(6.0) and minor == pytest.approx(1.0)
    assert math.sin(angle - 0.6) == pytest.approx(0.0, abs=1e-9)  # along the rotated major axis, either way


def test_windows_spikes_and_detections():
    rng = np.random.default_rng(2)
    laps = np.vstack([ring(140, radius=1.5 + 0.1 * k) for k in range(4)])
    ranges = np.linalg.norm(laps - BEACON, axis=1) + rng.normal(0, 0.03, len(laps))
    ranges[50] += 5.0  # a glitch
    keep = gate_spikes(laps, ranges)
    assert not keep[50] and keep.sum() >= len(laps) - 3
    windows = windows_of(laps, ranges)
    assert windows and all(len(r) == 70 for _, r in windows)
    steps = np.linalg.norm(np.diff(windows[0][0][:, :2], axis=0), axis=1)
    assert steps.min() >= 0.1 - 1e-9
    detection = locate("A1", laps, ranges, anchor_z=1.2)
    assert detection.detections == len(windows_of(laps[keep], ranges[keep]))
    assert np.hypot(detection.x_m - 4.0, detection.y_m - 1.5) < 0.03


def test_a_long_first_range_or_a_short_nlos_stretch_is_dropped_and_the_rest_kept():
    # judged against the last range kept, one long first range had every later one thrown out
    rng = np.random.default_rng(3)
    tags = ring(140, radius=1.5)
    ranges = np.linalg.norm(tags - BEACON, axis=1) + rng.normal(0, 0.03, len(tags))
    ranges[0] += 1.1  # an NLOS path round a box
    ranges[60:63] += 0.6  # three in a row
    keep = gate_spikes(tags, ranges)
    assert not keep[0] and not keep[60:63].any()
    assert keep.sum() == len(tags) - 4


def test_a_beacon_no_window_places_is_placed_with_a_covariance_that_says_so():
    """a straight flight (every window refused) still gives the beacon, quality "whole log",
    near the truth on the side it fits better, with the mirror image across the line in its covariance."""
    rng = np.random.default_rng(4)
    xs = np.linspace(0, 8, 400)
    line = np.column_stack([xs, 0.02 * np.sin(xs), np.full(400, 0.78)])
    ranges = np.linalg.norm(line - BEACON, axis=1) + rng.normal(0, 0.03, 400)
    found = locate("A1", line, ranges, anchor_z=BEACON[2])
    assert found is not None and found.quality == "whole log" and found.detections == 0
    assert found.windows_rejected.get("straight-line trajectory", 0) > 0
    mirrored = min(np.hypot(found.x_m - 4.0, found.y_m - 1.5), np.hypot(found.x_m - 4.0, found.y_m + 1.5))
    assert mirrored < 0.1  # the beacon, or its mirror image across the line: the ranges cannot tell
    assert found.mirror and found.std_y_m > 1.0  # … and the covariance says so, across the line
