"""trilaterate and the whole-log fit on synthetic geometry, where the answer is known exactly."""

from __future__ import annotations

import numpy as np
import pytest
from rings import BEACON, ring

from bimnav.uwb import DegenerateGeometryError, trilaterate


def test_exact_ranges_give_the_exact_position():
    tags = ring()
    fit = trilaterate(tags, np.linalg.norm(tags - BEACON, axis=1), anchor_z=BEACON[2], loss="linear")
    assert (fit.x_m, fit.y_m) == pytest.approx((4.0, 1.5), abs=1e-6)
    assert fit.residual_rms_m < 1e-6 and fit.bearing_spread_deg > 300


def test_noise_bias_and_outliers():
    rng = np.random.default_rng(0)
    tags = ring()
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
