"""Inverted trilateration on real UWB logs with motion-capture / RTK ground truth (../shared/uwb)."""

from __future__ import annotations

import functools
from collections import Counter, defaultdict

import numpy as np
import pytest
from scipy.optimize import least_squares

from bimnav.app.services.uwb_files import read_anchors, read_ranges
from bimnav.uwb import DegenerateGeometryError, calibrate_bias, gate_spikes, locate, trilaterate, windows_of
from conftest import SHARED


@functools.cache
def _errors(dataset):
    """Per anchor: bimnav's error, the paper's plain method's error (computed here, independently),
    the detection, and the windows refused (all against the log's ground truth)."""
    log = read_ranges(SHARED / "uwb" / dataset / "ranges.csv")
    anchors = read_anchors(SHARED / "uwb" / dataset / "anchors.csv")
    by_seq = defaultdict(list)
    for seq, tag, anchor in log.groups:
        by_seq[(seq, tag)].append(anchor)
    errors, plain, found, rejected = {}, {}, {}, Counter()
    for (seq, tag), names in sorted(by_seq.items()):
        for anchor in names:
            # the bias is calibrated on the other anchors of the same run, never the one evaluated
            others = [o for o in names if o != anchor]
            positions = np.vstack([log.groups[(seq, tag, o)][1] for o in others])
            ranges = np.concatenate([log.groups[(seq, tag, o)][2] for o in others])
            truth = np.vstack([np.tile(anchors[o], (len(log.groups[(seq, tag, o)][2]), 1)) for o in others])
            bias = calibrate_bias(positions, ranges, truth)
            _, p, r = log.groups[(seq, tag, anchor)]
            x, y, z = anchors[anchor]
            plain[anchor] = float(np.hypot(*(_paper_plain(p, r - bias, z) - (x, y))))
            detection = locate(anchor, p, r, anchor_z=z, bias_m=bias, rejected=rejected)
            if detection is not None:
                errors[anchor] = float(np.hypot(detection.x_m - x, detection.y_m - y))
                found[anchor] = detection
    return errors, plain, found, rejected


def _paper_plain(positions, ranges, anchor_z):
    """The paper's plain method, written out here: Eq. 4-6 (square the range equations, subtract the
    last, pseudo-inverse) on every range, refined by Trust Region Reflective on the range residuals
    (Eq. 7), no gate, no robust loss, no windows."""
    xy = positions[:, :2]
    d = np.sqrt(np.clip(ranges ** 2 - (anchor_z - positions[:, 2]) ** 2, 0, None))
    a = 2 * (xy[:-1] - xy[-1])
    b = (xy[:-1] ** 2).sum(axis=1) - (xy[-1] ** 2).sum() - d[:-1] ** 2 + d[-1] ** 2
    start = np.linalg.pinv(a) @ b
    return least_squares(lambda q: ranges - np.sqrt(((xy - q) ** 2).sum(axis=1) + (anchor_z - positions[:, 2]) ** 2),
                         start, method="trf").x


# How much worse than the paper's plain method one beacon may come out. The ground truth itself is off
# by some delta (rcv_uwb: the ~5 cm from the anchor's marker body to its antenna, README; hanyang: the
# anchors' frame and the RTK frame agree to < 8 cm, README, plus an unknown lever arm), and a truth off by
# delta can move the difference of two errors by up to 2 delta: only delta is allowed.
TOLERANCE_M = {"rcv_uwb": 0.05, "hanyang_outdoor": 0.08}


@pytest.mark.parametrize("dataset", ["rcv_uwb", "hanyang_outdoor"])
def test_every_beacon_the_paper_places_is_placed_and_none_worse(dataset):
    """every anchor the paper's plain method places (every anchor of every run) is placed, on
    each within the tolerance of the plain method's error, and on average better than it."""
    errors, plain, _, _ = _errors(dataset)
    assert set(errors) == set(plain) and len(errors) == {"rcv_uwb": 24, "hanyang_outdoor": 32}[dataset]
    worse = {a: (round(errors[a], 3), round(plain[a], 3)) for a in errors if errors[a] > plain[a] + TOLERANCE_M[dataset]}
    assert not worse, worse
    assert np.mean(list(errors.values())) < np.mean(list(plain.values()))


def test_rcv_uwb_planar_sequences_within_15_cm_with_calibrated_bias():
    errors, _, found, rejected = _errors("rcv_uwb")
    planar = {a: e for a, e in errors.items() if a.split("_")[0] in {"s1", "s2", "s3", "s6"}}
    assert len(planar) == 16  # every anchor of the planar sequences is found
    assert np.mean(list(planar.values())) <= 0.15
    assert all(found[a].quality == "windows" and found[a].detections >= 3 for a in planar)
    assert rejected["straight-line trajectory"] > 0


def test_rcv_uwb_hover_and_line_flights_place_every_anchor_and_say_the_data_were_poor():
    """Sequence 4 hovers in a 20 cm box and sequence 5 flies back and forth along a line, so no window
    holds: each anchor is placed from the whole fit, says so (quality "whole log"), and where the hover
    leaves the estimate metres off its covariance is wide, not confident."""
    errors, _, found, _ = _errors("rcv_uwb")
    weak = [a for a in errors if a.startswith(("s4_", "s5_"))]
    assert len(weak) == 8 and all(found[a].quality == "whole log" and found[a].detections == 0 for a in weak)
    for a in weak:
        if errors[a] > 1.0:  # s4_a3, s4_a4, s5_a4: the ellipse says metres, or the mirror image is named
            d = found[a]
            assert d.mirror or max(d.std_x_m, d.std_y_m) > 0.15, (a, errors[a], d.std_x_m, d.std_y_m)


def test_hanyang_outdoor_every_anchor_of_every_run_with_what_was_gated():
    errors, _, found, rejected = _errors("hanyang_outdoor")
    # RTK ground truth with an unknown antenna-to-tag lever arm and the walker's body in the way
    assert np.mean(list(errors.values())) <= 0.2
    assert max(errors.values()) <= 0.5
    # straight legs out to 50 m: LOS_A_2_A12 has no window of usable geometry, and is placed all the same
    assert found["LOS_A_2_A12"].quality == "whole log" and errors["LOS_A_2_A12"] < 0.3
    # the gross short-range glitches (README) are gated, counted, and reported per anchor
    assert rejected["range spike"] == sum(d.ranges_gated for d in found.values()) > 0
    assert all(d.report()["ranges_gated"] == ({"range spike": d.ranges_gated} if d.ranges_gated else {})
               for d in found.values())


def test_on_a_real_line_flight_the_building_breaks_the_mirror_tie():
    """rcv_uwb sequence 5 flies along a line: one window of anchor s5_a4 fits its mirror image
    about as well. Told which side of the line the building allows, the estimate lands by the truth."""
    log = read_ranges(SHARED / "uwb" / "rcv_uwb" / "ranges.csv")
    truth = read_anchors(SHARED / "uwb" / "rcv_uwb" / "anchors.csv")["s5_a4"]
    _, positions, ranges = log.groups[("sequence5", "0", "s5_a4")]
    keep = gate_spikes(positions, ranges)
    centre = positions[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(positions[:, :2] - centre)
    normal = np.array([-vt[0][1], vt[0][0]])
    side = np.sign(np.dot(np.array(truth[:2]) - centre, normal))
    ambiguous = 0
    for window_positions, window_ranges in windows_of(positions[keep], ranges[keep]):
        try:
            trilaterate(window_positions, window_ranges, anchor_z=truth[2], bias_m=0.22)
        except DegenerateGeometryError as exc:
            if exc.reason != "mirror ambiguity":
                continue
            ambiguous += 1
            fit = trilaterate(window_positions, window_ranges, anchor_z=truth[2], bias_m=0.22,
                              prefer=lambda x, y: np.sign(np.dot(np.array([x, y]) - centre, normal)) == side,
                              min_bearing_spread_deg=15.0)
            assert np.hypot(fit.x_m - truth[0], fit.y_m - truth[1]) < 0.2
    assert ambiguous >= 1
