"""trilaterate on synthetic geometry, where the answer is known exactly."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.uwb import DegenerateGeometryError, gate_spikes, locate, trilaterate, windows_of

BEACON = np.array([4.0, 1.5, 1.2])


def _ring(n=70, centre=(3.0, 1.0), radius=2.0, z=0.78):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), np.full(n, z)])


def test_exact_ranges_give_the_exact_position():
    tags = _ring()
    fit = trilaterate(tags, np.linalg.norm(tags - BEACON, axis=1), anchor_z=BEACON[2], loss="linear")
    assert (fit.x_m, fit.y_m) == pytest.approx((4.0, 1.5), abs=1e-6)
    assert fit.residual_rms_m < 1e-6 and fit.bearing_spread_deg > 300


def test_noise_bias_and_outliers():
    rng = np.random.default_rng(0)
    tags = _ring()
    truth = np.linalg.norm(tags - BEACON, axis=1)
    noisy = truth + 0.2 + rng.normal(0, 0.05, len(truth))
    noisy[::10] += rng.uniform(0.5, 2.0, 7)  # NLOS outliers
    for loss in ("soft_l1", "huber", "linear"):
        fit = trilaterate(tags, noisy, anchor_z=1.2, bias_m=0.2, loss=loss)
        assert np.hypot(fit.x_m - 4.0, fit.y_m - 1.5) < 0.05, loss
        assert fit.n_used <= 70 - 6  # the NLOS-long ranges were dropped before the final fit
        assert 0.0 < fit.std_m[0] < 0.1  # the covariance is finite and small


def test_a_straight_line_is_refused_at_any_length():
    for length in (1.0, 5.0, 30.0):
        xs = np.linspace(0, length, 70)
        tags = np.column_stack([xs, np.zeros(70), np.full(70, 0.78)])
        with pytest.raises(DegenerateGeometryError) as caught:
            trilaterate(tags, np.linalg.norm(tags - BEACON, axis=1), anchor_z=1.2)
        assert caught.value.reason == "straight-line trajectory"


def test_a_nearly_straight_path_never_gives_a_confident_wrong_answer():
    rng = np.random.default_rng(1)
    wrong = answered = 0
    for _ in range(60):
        xs = np.linspace(0, rng.uniform(2, 10), 70)
        wobble = rng.uniform(0.0, 0.3) * np.sin(np.linspace(0, rng.uniform(1, 6), 70))
        tags = np.column_stack([xs, wobble, np.full(70, 0.78)])
        ranges = np.linalg.norm(tags - BEACON, axis=1) + rng.normal(0, 0.05, 70)
        try:
            fit = trilaterate(tags, ranges, anchor_z=1.2)
        except DegenerateGeometryError as exc:
            assert exc.reason in {"straight-line trajectory", "mirror ambiguity", "narrow view", "ill-conditioned"}
            continue
        answered += 1
        wrong += np.hypot(fit.x_m - 4.0, fit.y_m - 1.5) > 0.5
    assert wrong == 0 and answered > 0  # some wobbly paths do pin the beacon down, and rightly


def test_windows_spikes_and_detections():
    rng = np.random.default_rng(2)
    laps = np.vstack([_ring(140, radius=1.5 + 0.1 * k) for k in range(4)])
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
    tags = _ring(140, radius=1.5)
    ranges = np.linalg.norm(tags - BEACON, axis=1) + rng.normal(0, 0.03, len(tags))
    ranges[0] += 1.1  # an NLOS path round a box
    ranges[60:63] += 0.6  # three in a row
    keep = gate_spikes(tags, ranges)
    assert not keep[0] and not keep[60:63].any()
    assert keep.sum() == len(tags) - 4


def test_the_bias_is_estimated_from_a_zigzag_round_the_beacon():
    """estimate_bias, over seeds: a zigzag of two radii round the beacon (the survey's pattern) pins
    the tag's bias to 3 cm under 5 cm noise and 10 % NLOS ranges (0.1-0.6 m long)."""
    from bimnav.uwb import estimate_bias

    for seed in range(5):
        rng = np.random.default_rng(seed)
        bias = rng.uniform(0.1, 0.35)  # the real logs' range (shared/uwb READMEs)
        a = rng.uniform(0, 2 * np.pi) + np.linspace(0, 2 * np.pi, 140, endpoint=False)
        radius = np.where(np.arange(140) % 2, 1.0, 2.5)
        tags = np.column_stack([4 + radius * np.cos(a), 1.5 + radius * np.sin(a), np.full(140, 0.3)])
        ranges = np.linalg.norm(tags - BEACON, axis=1) + bias + rng.normal(0, 0.05, 140)
        nlos = rng.random(140) < 0.1
        ranges[nlos] += rng.uniform(0.1, 0.6, nlos.sum())
        estimated, std = estimate_bias(tags, ranges, anchor_z=BEACON[2])
        assert abs(estimated - bias) < 0.03 and std < 0.02, (seed, estimated, bias, std)


def test_a_beacon_no_window_places_is_placed_with_a_covariance_that_says_so():
    """Issue #19: a straight flight (every window refused) still gives the beacon, quality "whole log",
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


@pytest.mark.parametrize("bias", [False, True])
def test_the_range_residuals_jacobian_is_the_finite_differences_one(bias):
    """The closed-form Jacobian that Trust Region Reflective is given agrees with scipy's own finite
    differences (what it used before) at random beacons, tag positions and heights."""
    from scipy.optimize._numdiff import approx_derivative

    from bimnav.uwb.trilateration import _Ranges

    rng = np.random.default_rng(7)
    for _ in range(20):
        tags = np.column_stack([rng.uniform(-5, 5, (30, 2)), rng.uniform(0, 1, 30)])
        model = _Ranges(tags, rng.uniform(1, 8, 30), anchor_z=float(rng.uniform(0, 2)), bias=bias)
        q = np.r_[rng.uniform(-6, 6, 2), [rng.uniform(0, 0.5)] if bias else []]
        numeric = approx_derivative(model.residuals, q, method="3-point")
        assert model.jacobian(q) == pytest.approx(numeric, abs=1e-6)


class _NumpyRanges:
    """The range residuals and Jacobian in numpy, as ``_Ranges`` wrote them before its compiled fit: the
    problem handed to SciPy's own ``least_squares`` in the tests below."""

    def __init__(self, tags, ranges, anchor_z, bias):
        self.xy, self.ranges, self.bias, self.dz2 = tags[:, :2], ranges, bias, (anchor_z - tags[:, 2]) ** 2

    def residuals(self, q):
        res = self.ranges - np.sqrt(((self.xy - q[:2]) ** 2).sum(axis=1) + self.dz2)
        return res - q[2] if self.bias else res

    def jacobian(self, q):
        offset = self.xy - q[:2]
        distance = np.maximum(np.sqrt((offset ** 2).sum(axis=1) + self.dz2), 1e-12)
        columns = offset / distance[:, None]
        return np.column_stack([columns, -np.ones(len(distance))]) if self.bias else columns


def test_the_compiled_trust_region_reflective_takes_scipys_steps():
    """The fit (bimnav.uwb._trf) against scipy.optimize.least_squares(method="trf") on the same
    problems: every loss, with and without the bias as an unknown, tags all round or along a line,
    NLOS ranges among them, starts a metre off. The same answer to rounding, the same Jacobian, the
    same termination."""
    from scipy.optimize import least_squares

    from bimnav.uwb.trilateration import _Ranges

    for seed in range(150):
        rng = np.random.default_rng(seed)
        m, bias, beacon = int(rng.integers(6, 300)), seed % 3 == 0, rng.uniform(-5, 5, 2)
        if seed % 5 == 0:  # nearly along a line: a mirror image fits about as well
            tags = np.column_stack([rng.uniform(-3, 3, m), rng.normal(0, 0.05, m), np.full(m, 0.3)])
        else:
            turn, reach = rng.uniform(0, 2 * np.pi, m), rng.uniform(0.5, 4, m)
            tags = np.column_stack([beacon + np.column_stack([reach * np.cos(turn), reach * np.sin(turn)]),
                                    np.full(m, 0.3)])
        ranges = np.linalg.norm(tags - [*beacon, 1.2], axis=1) + 0.2 * bias + rng.normal(0, 0.05, m)
        ranges[rng.random(m) < 0.15] += rng.uniform(0.5, 3)
        loss, f_scale = ["linear", "soft_l1", "huber", "cauchy", "arctan"][seed % 5], float(rng.choice([0.1, 1.0]))
        start = np.r_[beacon + rng.normal(0, 1, 2), [0.0] if bias else []]
        reference = _NumpyRanges(tags, ranges, 1.2, bias)
        expected = least_squares(reference.residuals, start, jac=reference.jacobian, method="trf", loss=loss,
                                 f_scale=f_scale)
        got = _Ranges(tags, ranges, 1.2, bias=bias).fit(start, loss=loss, f_scale=f_scale)
        assert got.x == pytest.approx(expected.x, abs=1e-7), seed
        assert got.jac == pytest.approx(expected.jac, abs=1e-7), seed
        assert (got.success, got.message) == (expected.success, expected.message), seed
        assert np.array_equal(_Ranges(tags, ranges, 1.2, bias=bias).residuals(got.x), reference.residuals(got.x))


def test_a_fit_refuses_an_unknown_loss_and_a_start_it_cannot_evaluate():
    from bimnav.errors import BimnavError
    from bimnav.uwb.trilateration import _Ranges

    angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    tags = np.column_stack([3 + 2 * np.cos(angles), 1 + 2 * np.sin(angles), np.full(12, 0.8)])
    model = _Ranges(tags, np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1), 1.2)
    with pytest.raises(BimnavError, match="unknown loss 'l2': one of linear, soft_l1, huber, cauchy, arctan"):
        model.fit(np.zeros(2), loss="l2")
    with pytest.raises(BimnavError, match="must be finite"):
        model.fit(np.array([np.nan, 0.0]))
