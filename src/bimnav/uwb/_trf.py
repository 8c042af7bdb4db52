"""Trust Region Reflective on the range residuals, compiled (numba): SciPy's ``least_squares(method="trf")``
for the problems :mod:`bimnav.uwb.trilateration` poses (no bounds, its defaults: ``x_scale=1``, the
exact trust-region solver on the SVD, ``ftol = xtol = gtol = 1e-8``, at most 100 evaluations per
unknown), step for step as ``scipy.optimize._lsq.trf.trf_no_bounds`` and ``common.solve_lsq_trust_region``
take them, without their per-call cost (some 0.4 ms an iteration on 70 ranges, most of a survey's time).

The residual of range ``i`` at the beacon ``q = (x, y[, bias])`` is ``ranges_i − |(xy_i, z_i) − (q, anchor z)|
[− bias]``; ``dz2`` holds the squared height differences. Losses as SciPy's, by code: see ``LOSSES``.
The sums are not in BLAS's order, so the answers agree with SciPy's to rounding, not to the bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LOSSES = {"linear": 0, "soft_l1": 1, "huber": 2, "cauchy": 3, "arctan": 4}
MESSAGES = {  # scipy.optimize._lsq.least_squares.TERMINATION_MESSAGES
    0: "The maximum number of function evaluations is exceeded.",
    1: "`gtol` termination condition is satisfied.",
    2: "`ftol` termination condition is satisfied.",
    3: "`xtol` termination condition is satisfied.",
    4: "Both `ftol` and `xtol` termination conditions are satisfied.",
}
EPS = float(np.finfo(float).eps)
TOL = 1e-8  # ftol, xtol and gtol


@njit(cache=True)
def residuals(xy, dz2, ranges, bias, q):
    out = np.empty(ranges.shape[0])
    for i in range(ranges.shape[0]):
        dx, dy = xy[i, 0] - q[0], xy[i, 1] - q[1]
        out[i] = ranges[i] - math.sqrt((dx * dx + dy * dy) + dz2[i])
        if bias:
            out[i] -= q[2]
    return out


@njit(cache=True)
def jacobian(xy, dz2, bias, q):
    m = xy.shape[0]
    out = np.empty((m, 3 if bias else 2))
    for i in range(m):
        dx, dy = xy[i, 0] - q[0], xy[i, 1] - q[1]
        distance = max(math.sqrt((dx * dx + dy * dy) + dz2[i]), 1e-12)
        out[i, 0] = dx / distance
        out[i, 1] = dy / distance
        if bias:
            out[i, 2] = -1.0
    return out


@njit(cache=True)
def _rho(f, loss, f_scale):
    """SciPy's loss at ``z = (f / f_scale)²``: ρ(z) and its first two derivatives (3×m), unscaled."""
    m = f.shape[0]
    rho = np.empty((3, m))
    for i in range(m):
        z = (f[i] / f_scale) ** 2
        if loss == 1:  # soft_l1
            t = 1 + z
            rho[0, i], rho[1, i], rho[2, i] = 2 * (t ** 0.5 - 1), t ** -0.5, -0.5 * t ** -1.5
        elif loss == 2:  # huber
            if z <= 1:
                rho[0, i], rho[1, i], rho[2, i] = z, 1.0, 0.0
            else:
                rho[0, i], rho[1, i], rho[2, i] = 2 * z ** 0.5 - 1, z ** -0.5, -0.5 * z ** -1.5
        elif loss == 3:  # cauchy
            t = 1 + z
            rho[0, i], rho[1, i], rho[2, i] = math.log1p(z), 1 / t, -1 / t ** 2
        else:  # arctan
            t = 1 + z ** 2
            rho[0, i], rho[1, i], rho[2, i] = math.atan(z), 1 / t, -2 * z / t ** 2
    return rho


@njit(cache=True)
def _cost(f, loss, f_scale):
    """A trial step's cost, as ``least_squares``'s loss gives it with ``cost_only``."""
    if loss == 0:
        return 0.5 * np.dot(f, f)
    return 0.5 * f_scale ** 2 * np.sum(_rho(f, loss, f_scale)[0])


@njit(cache=True)
def _scaled(jac, f, loss, f_scale):
    """The cost at an accepted point, and ``common.scale_for_robust_loss_function``'s Jacobian and
    residuals (those of the loss's quadratic model) there."""
    if loss == 0:
        return 0.5 * np.dot(f, f), jac, f
    rho = _rho(f, loss, f_scale)
    c2 = f_scale ** 2
    out_j, out_f = jac.copy(), f.copy()
    for i in range(f.shape[0]):
        scale = rho[1, i] + 2 * (rho[2, i] / c2) * f[i] ** 2
        scale = (EPS if scale < EPS else scale) ** 0.5
        out_f[i] = f[i] * (rho[1, i] / scale)
        for k in range(jac.shape[1]):
            out_j[i, k] = scale * jac[i, k]
    return 0.5 * np.sum(rho[0] * c2), out_j, out_f


@njit(cache=True)
def _phi(alpha, suf, s, delta):
    denom = s ** 2 + alpha
    p_norm = np.linalg.norm(suf / denom)
    return p_norm - delta, -np.sum(suf ** 2 / denom ** 3) / p_norm


@njit(cache=True)
def _trust_region_step(n, m, uf, s, v, delta, initial_alpha):
    """``common.solve_lsq_trust_region`` (More's method on the SVD), ``rtol=0.01``, ``max_iter=10``."""
    suf = s * uf
    full_rank = s[-1] > EPS * m * s[0] if m >= n else False
    if full_rank:
        p = -v.dot(uf / s)
        if np.linalg.norm(p) <= delta:
            return p, 0.0
    alpha_upper = np.linalg.norm(suf) / delta
    alpha_lower = 0.0
    if full_rank:
        phi, phi_prime = _phi(0.0, suf, s, delta)
        alpha_lower = -phi / phi_prime
    if not full_rank and initial_alpha == 0:
        alpha = max(0.001 * alpha_upper, (alpha_lower * alpha_upper) ** 0.5)
    else:
        alpha = initial_alpha
    for _ in range(10):
        if alpha < alpha_lower or alpha > alpha_upper:
            alpha = max(0.001 * alpha_upper, (alpha_lower * alpha_upper) ** 0.5)
        phi, phi_prime = _phi(alpha, suf, s, delta)
        if phi < 0:
            alpha_upper = alpha
        ratio = phi / phi_prime
        alpha_lower = max(alpha_lower, alpha - ratio)
        alpha -= (phi + delta) * ratio / delta
        if abs(phi) < 0.01 * delta:
            break
    p = -v.dot(suf / (s ** 2 + alpha))
    p *= delta / np.linalg.norm(p)
    return p, alpha


@njit(cache=True)
def trf(xy, dz2, ranges, bias, x0, loss, f_scale):
    """The fit from ``x0``: ``(x, jac, status)`` as ``least_squares`` returns ``x``, ``jac`` (the loss's
    scaled Jacobian at ``x``) and ``status`` (0: out of evaluations; 1-4: converged, see ``MESSAGES``);
    status −3 when the residuals at ``x0`` are not finite (``least_squares`` raises)."""
    x = x0.copy()
    f_true = residuals(xy, dz2, ranges, bias, x)
    if not np.all(np.isfinite(f_true)):
        return x, jacobian(xy, dz2, bias, x), -3
    nfev, n, m = 1, x.shape[0], ranges.shape[0]
    max_nfev = 100 * n
    cost, jac, f = _scaled(jacobian(xy, dz2, bias, x), f_true, loss, f_scale)
    g = jac.T.dot(f)
    delta = np.linalg.norm(x)
    if delta == 0:
        delta = 1.0
    alpha = 0.0
    status = -1  # none yet
    while True:
        if np.max(np.abs(g)) < TOL:
            status = 1
        if status != -1 or nfev == max_nfev:
            break
        u, s, vt = np.linalg.svd(jac, full_matrices=False)
        v = vt.T
        uf = u.T.dot(f)
        actual_reduction = -1.0
        x_new, f_new, cost_new = x, f, cost
        while actual_reduction <= 0 and nfev < max_nfev:
            step, alpha_next = _trust_region_step(n, m, uf, s, v, delta, alpha)
            alpha = alpha_next
            js = jac.dot(step)
            predicted_reduction = -(0.5 * np.dot(js, js) + np.dot(step, g))
            x_new = x + step
            f_new = residuals(xy, dz2, ranges, bias, x_new)
            nfev += 1
            step_norm = np.linalg.norm(step)
            if not np.all(np.isfinite(f_new)):
                delta = 0.25 * step_norm
                continue
            cost_new = _cost(f_new, loss, f_scale)
            actual_reduction = cost - cost_new
            # common.update_tr_radius
            if predicted_reduction > 0:
                ratio = actual_reduction / predicted_reduction
            elif predicted_reduction == 0 and actual_reduction == 0:
                ratio = 1.0
            else:
                ratio = 0.0
            delta_new = delta
            if ratio < 0.25:
                delta_new = 0.25 * step_norm
            elif ratio > 0.75 and step_norm > 0.95 * delta:
                delta_new = delta * 2.0
            # common.check_termination
            ftol_met = actual_reduction < TOL * cost and ratio > 0.25
            xtol_met = step_norm < TOL * (TOL + np.linalg.norm(x))
            if ftol_met or xtol_met:
                status = 4 if ftol_met and xtol_met else 2 if ftol_met else 3
                break
            alpha *= delta / delta_new
            delta = delta_new
        if actual_reduction > 0:
            x, f_true, cost = x_new, f_new, cost_new
            _, jac, f = _scaled(jacobian(xy, dz2, bias, x), f_true, loss, f_scale)
            g = jac.T.dot(f)
    return x, jac, max(status, 0)
