"""The compiled Trust Region Reflective (bimnav.uwb._trf) against SciPy: least_squares(method="trf") on the
same problems, its loss functions, and finite differences for the residuals' Jacobian."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize._lsq.least_squares import IMPLEMENTED_LOSSES

from bimnav.uwb import _trf


@pytest.mark.parametrize("loss", ["soft_l1", "huber", "cauchy", "arctan"])
def test_the_losses_and_their_derivatives_are_scipys(loss):
    rng = np.random.default_rng(1)
    f = np.concatenate([rng.normal(0, 0.1, 200), rng.normal(0, 3, 200), [0.0, 1.0, -1.0]])
    for f_scale in (0.1, 1.0, 2.5):
        z = (f / f_scale) ** 2
        expected = np.empty((3, len(z)))
        IMPLEMENTED_LOSSES[loss](z, expected, cost_only=False)
        assert np.allclose(_trf._rho(f, _trf.LOSSES[loss], f_scale), expected, rtol=1e-12, atol=1e-15)


def test_the_residuals_are_the_range_less_the_distance_in_closed_form():
    rng = np.random.default_rng(2)
    xy, z = rng.uniform(-5, 5, (40, 2)), rng.uniform(0, 1, 40)
    ranges, anchor_z, q = rng.uniform(1, 8, 40), 1.2, np.array([0.5, -1.0, 0.15])
    dz2 = (anchor_z - z) ** 2
    distance = np.sqrt(((xy - q[:2]) ** 2).sum(axis=1) + dz2)
    assert np.allclose(_trf.residuals(xy, dz2, ranges, False, q[:2]), ranges - distance, rtol=1e-14)
    assert np.allclose(_trf.residuals(xy, dz2, ranges, True, q), ranges - distance - q[2], rtol=1e-14)
    jac = _trf.jacobian(xy, dz2, True, q)
    assert np.allclose(jac[:, :2], (xy - q[:2]) / distance[:, None]) and (jac[:, 2] == -1).all()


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
