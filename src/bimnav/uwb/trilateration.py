"""Inverted trilateration: a beacon's position from the robot's own poses and ranges (paper §3.2).

The beacon's height is known (it stands on equipment), so only its plan position is unknown.
The paper's linear least squares (Eq. 4–6: square the range equations, subtract the last one,
solve with the pseudo-inverse) gives the start; Trust Region Reflective refines it on the range
residuals (Eq. 7): SciPy's ``least_squares(method="trf")``, step for step, compiled (:mod:`bimnav.uwb._trf`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from bimnav.errors import BimnavError
from bimnav.uwb import _trf


class DegenerateGeometryError(BimnavError):
    """The robot's positions do not pin the beacon down (too few, a straight line, too narrow a view)."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


@dataclass(frozen=True)
class Trilateration:
    """A beacon estimate: plan position, its 2×2 covariance (m²), and how well it is determined."""

    x_m: float
    y_m: float
    z_m: float
    covariance: np.ndarray
    residual_rms_m: float
    residual_max_m: float
    bearing_spread_deg: float  # the widest angle between the robot positions, seen from the beacon
    condition_number: float
    n_used: int

    @property
    def std_m(self) -> tuple[float, float]:
        return (math.sqrt(max(self.covariance[0, 0], 0.0)), math.sqrt(max(self.covariance[1, 1], 0.0)))


MIN_POSITIONS = 6
NLOS_SIGMAS = 3.0
MIN_BEARING_SPREAD_DEG = 25.0
MAX_CONDITION = 1e3


class _Ranges:
    """The range residuals of a beacon at plan position ``p`` heard from tag ``positions``:
    ``range_i − √(|xy_i − p|² + (anchor_z − z_i)²)`` (Eq. 7), and with ``bias`` the tag's range bias as a
    third unknown (``− b``); with their Jacobian in closed form, which Trust Region Reflective would
    otherwise estimate by finite differences (a residual call per unknown and step)."""

    def __init__(self, positions: np.ndarray, ranges: np.ndarray, anchor_z: float, *, bias: bool = False) -> None:
        self.xy = np.ascontiguousarray(positions[:, :2], dtype=float)
        self.ranges, self.bias = np.ascontiguousarray(ranges, dtype=float), bias
        self.dz2 = np.ascontiguousarray((anchor_z - positions[:, 2]) ** 2, dtype=float)

    def residuals(self, q: np.ndarray) -> np.ndarray:
        return _trf.residuals(self.xy, self.dz2, self.ranges, self.bias, np.asarray(q, dtype=float))

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return _trf.jacobian(self.xy, self.dz2, self.bias, np.asarray(q, dtype=float))

    def fit(self, start: np.ndarray, *, loss: str = "linear", f_scale: float = 1.0) -> _Fit:
        """Trust Region Reflective from ``start``: ``scipy.optimize.least_squares(method="trf")``'s steps,
        compiled (:mod:`bimnav.uwb._trf`), with its loss functions (``linear``, ``soft_l1``, ``huber``,
        ``cauchy``, ``arctan``) at scale ``f_scale``."""
        if loss not in _trf.LOSSES:
            raise BimnavError(f"unknown loss {loss!r}: one of {', '.join(_trf.LOSSES)}")
        x, jac, status = _trf.trf(self.xy, self.dz2, self.ranges, self.bias, np.array(start, dtype=float),
                                  _trf.LOSSES[loss], float(f_scale))
        if status < 0:
            raise BimnavError("positions and ranges must be finite")  # (the start's residuals are not)
        return _Fit(x, jac, status)


@dataclass(frozen=True)
class _Fit:
    """A fit's answer, as ``least_squares`` names it: ``x``, ``jac`` (the loss's scaled Jacobian at ``x``)
    and whether it converged (``success``, ``message``)."""

    x: np.ndarray
    jac: np.ndarray
    status: int

    @property
    def success(self) -> bool:
        return self.status > 0

    @property
    def message(self) -> str:
        return _trf.MESSAGES[self.status]


def trilaterate(
    positions: np.ndarray,
    ranges: np.ndarray,
    *,
    anchor_z: float,
    loss: str = "soft_l1",
    bias_m: float = 0.0,
    f_scale_m: float = 0.1,
    prefer: Callable[[float, float], bool] | None = None,
    min_bearing_spread_deg: float = MIN_BEARING_SPREAD_DEG,
    weak_geometry: bool = False,
) -> Trilateration:
    """The beacon at height ``anchor_z`` that best explains ``ranges`` (N) from tag ``positions`` (N×3).

    ``bias_m`` is the device's known constant range bias (subtracted); ``loss`` is the fit's, as
    ``least_squares`` names it (``linear``, ``soft_l1``, ``huber``, ``cauchy``, ``arctan``), at
    ``f_scale_m``. Geometry is judged relative to range, not by a fixed spread: a straight trajectory
    leaves a mirror solution at any length, so it is refused. When a mirror solution fits about as
    well, ``prefer(x, y)`` (is this spot possible in the building?) chooses. Raises
    :class:`DegenerateGeometryError` with its reason. With ``weak_geometry`` a poor geometry is
    reported instead of refused: no straight-line, view or conditioning test, and a mirror pair that
    fits about as well gives the point between the two (on the trajectory's axis) with the half
    distance between them in its covariance, across the axis.

    >>> angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    >>> tags = np.column_stack([3 + 2 * np.cos(angles), 1 + 2 * np.sin(angles), np.full(12, 0.8)])
    >>> ranges = np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1)
    >>> fit = trilaterate(tags, ranges, anchor_z=1.2)
    >>> round(fit.x_m, 3), round(fit.y_m, 3)
    (4.0, 1.5)
    """
    positions, ranges = _checked(positions, ranges, bias_m, lines_allowed=weak_geometry)
    xy = positions[:, :2]
    horizontal = np.sqrt(np.clip(ranges ** 2 - (anchor_z - positions[:, 2]) ** 2, 0.0, None))
    model = _Ranges(positions, ranges, anchor_z)
    fit = model.fit(_linear_estimate(xy, horizontal), loss=loss, f_scale=f_scale_m)
    if not fit.success:
        raise DegenerateGeometryError("did not converge", fit.message)
    best, mirror = _resolve_mirror(fit.x, xy, model, loss, f_scale_m, prefer, settle=weak_geometry)
    xy, model = _without_nlos(model, best, positions, ranges, anchor_z)
    if mirror is not None:  # the point between two mirror images: not a fit to refine
        result = _result(best, anchor_z, model.residuals(best), fit.jac, _bearing_spread_deg(xy, best), np.inf)
        across = np.outer(mirror, mirror) / 4  # half the distance between the two, squared, across the axis
        return replace(result, covariance=result.covariance + across)
    final = model.fit(best, loss=loss, f_scale=f_scale_m)
    estimate = final.x
    jacobian = final.jac
    condition = float(np.linalg.cond(jacobian))
    residuals = model.residuals
    if weak_geometry:
        return _result(estimate, anchor_z, residuals(estimate), jacobian, _bearing_spread_deg(xy, estimate), condition)
    if not np.isfinite(condition) or condition > MAX_CONDITION:
        raise DegenerateGeometryError("ill-conditioned", f"condition number {condition:.3g} > {MAX_CONDITION:g}")
    bearing = _bearing_spread_deg(xy, estimate)
    if bearing < min_bearing_spread_deg:
        raise DegenerateGeometryError("narrow view", f"the positions span {bearing:.1f}° seen from the beacon "
                                                     f"(< {min_bearing_spread_deg:g}°)")
    return _result(estimate, anchor_z, residuals(estimate), jacobian, bearing, condition)


def _without_nlos(model: _Ranges, best: np.ndarray, positions: np.ndarray, ranges: np.ndarray,
                  anchor_z: float) -> tuple[np.ndarray, _Ranges]:
    """The tag's plan positions and the range model without the ranges far longer than the fit at ``best``
    says (NLOS, outliers): a blocked line of sight only ever lengthens a range. All of them when too few
    would be left, or none is that long."""
    res = model.residuals(best)
    spread = max(1.4826 * float(np.median(np.abs(res - np.median(res)))), 0.03)
    keep = res <= np.median(res) + NLOS_SIGMAS * spread
    if keep.sum() >= MIN_POSITIONS and not keep.all():
        positions, ranges = positions[keep], ranges[keep]
        model = _Ranges(positions, ranges, anchor_z)
    return positions[:, :2], model


HUBER_SIGMAS = 3.0  # the whole-log fit's Huber loss is quadratic out to this many noise sigmas
MIN_NOISE_M = 0.02  # the noise estimate's floor: no TWR range is better than this
BIAS_STD_M = 0.05  # how far one beacon's range bias strays from the tag's calibrated one (shared/uwb: ±5 cm)


@dataclass(frozen=True)
class WholeFit:
    """:func:`fit_all`'s answer: the estimate, the noise it judged the ranges by, and whether the
    trajectory left a mirror image that fits about as well (then the covariance spans both)."""

    fit: Trilateration
    noise_m: float
    downweighted: int  # ranges beyond the Huber threshold (weighted down, not dropped)
    mirror: bool
    bias_m: float = 0.0  # the range bias the fit used: the one given, or the one it estimated
    bias_std_m: float = 0.0  # the estimated bias's standard deviation (0 when it was given)


def fit_all(positions: np.ndarray, ranges: np.ndarray, *, anchor_z: float, bias_m: float | None = 0.0,
            prefer: Callable[[float, float], bool] | None = None, independent: int | None = None,
            bias_std_m: float = BIAS_STD_M) -> WholeFit:
    """The paper's plain method over every range at once, made robust: the linear least squares of
    Eq. 4–6 starts Trust Region Reflective on the range residuals (Eq. 7), as in the paper; then the
    range noise σ is read off those residuals (1.4826 × their median absolute deviation, at least
    ``MIN_NOISE_M``) and the fit is refined with a Huber loss quadratic out to ``HUBER_SIGMAS`` σ, so a
    range far off (NLOS, a glitch) is weighted down rather than any range or window dropped. Nothing
    is refused for its geometry: a poor one shows in the covariance, which sums the noise's part (the
    Jacobian's, scaled by the residuals and by how many ranges share one ``independent`` position —
    ranges heard from one spot share its multipath), the part of a range bias off by ``bias_std_m``
    (how far a bias shifts the estimate: nothing seen from all round, metres from a hover), and, when
    the mirror image fits about as well, the distance to it (``prefer`` chooses between the two, as in
    :func:`trilaterate`, else the better fit is kept). Raises
    :class:`DegenerateGeometryError` only with too few positions, or all of them at one spot.

    With ``bias_m=None`` the tag's constant range bias is not known: it is estimated first, as a third
    unknown beside x and y (:func:`estimate_bias`), and the fit is made with it; its uncertainty then
    takes the place of ``bias_std_m``.

    >>> angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    >>> tags = np.column_stack([3 + 2 * np.cos(angles), 1 + 2 * np.sin(angles), np.full(40, 0.8)])
    >>> noise = np.random.default_rng(0).normal(0, 0.03, 40)
    >>> ranges = np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1) + 0.2 + noise
    >>> ranges[::10] += 1.0  # four NLOS ranges, a metre long
    >>> whole = fit_all(tags, ranges, anchor_z=1.2, bias_m=0.2)
    >>> round(whole.fit.x_m, 2), round(whole.fit.y_m, 2), whole.downweighted, whole.mirror
    (4.0, 1.51, 4, False)
    """
    estimated_std = 0.0
    if bias_m is None:
        bias_m, estimated_std = estimate_bias(positions, ranges, anchor_z=anchor_z)
        bias_std_m = estimated_std
    positions, ranges = _checked(positions, ranges, bias_m, lines_allowed=True)
    xy = positions[:, :2]
    horizontal = np.sqrt(np.clip(ranges ** 2 - (anchor_z - positions[:, 2]) ** 2, 0.0, None))
    model = _Ranges(positions, ranges, anchor_z)
    plain = model.fit(_linear_estimate(xy, horizontal))
    res = model.residuals(plain.x)
    noise = max(1.4826 * float(np.median(np.abs(res - np.median(res)))), MIN_NOISE_M)
    f_scale = HUBER_SIGMAS * noise
    fit = model.fit(plain.x, loss="huber", f_scale=f_scale)
    best, mirror = _resolve_mirror(fit.x, xy, model, "huber", f_scale, prefer, settle=True)
    if mirror is not None:  # keep the image that fits better; the covariance spans the two
        best = best - mirror / 2
        fit = model.fit(best, loss="huber", f_scale=f_scale)
    res = model.residuals(fit.x)
    downweighted = int((np.abs(res - np.median(res)) > f_scale).sum())
    result = _result(fit.x, anchor_z, res, fit.jac, _bearing_spread_deg(xy, fit.x), float(np.linalg.cond(fit.jac)))
    shared = len(ranges) / max(min(independent or len(ranges), len(ranges)), 1)
    # a common range offset b moves the estimate by b·g (the Gauss–Newton step for residuals shifted by b)
    g = np.linalg.pinv(fit.jac.T @ fit.jac) @ fit.jac.T @ np.ones(len(ranges))
    covariance = result.covariance * shared + bias_std_m ** 2 * np.outer(g, g)
    if mirror is not None:
        covariance = covariance + np.outer(mirror, mirror)
    return WholeFit(replace(result, covariance=covariance), noise, downweighted, mirror is not None, float(bias_m),
                    estimated_std)


def plain_fit(positions: np.ndarray, ranges: np.ndarray, *, anchor_z: float, bias_m: float = 0.0) -> np.ndarray:
    """The paper's plain method, for comparison: Eq. 4–6 on every range, refined by Trust Region
    Reflective on the range residuals (Eq. 7) — no gate, no robust loss, no windows. The plan position."""
    positions, ranges = _checked(positions, ranges, bias_m, lines_allowed=True)
    model = _Ranges(positions, ranges, anchor_z)
    return model.fit(_linear_estimate(model.xy, np.sqrt(np.clip(ranges ** 2 - model.dz2, 0.0, None)))).x


def estimate_bias(positions: np.ndarray, ranges: np.ndarray, *, anchor_z: float) -> tuple[float, float]:
    """The tag's constant range bias and its standard deviation, from one beacon's ranges alone: the
    bias as a third unknown beside the beacon's plan position, fitted as :func:`fit_all` fits (plain
    least squares from the linear estimate, then Huber at ``HUBER_SIGMAS`` of the noise). It needs the
    ranges to vary across the positions otherwise than by a shift: seen from all round at one
    distance, or from one side at several, the bias is pinned; heard from one spot it is not (a wide
    standard deviation says so). The real logs' biases (shared/uwb) are 0.1–0.35 m.

    >>> angles = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    >>> radius = np.where(np.arange(40) % 2, 1.0, 2.5)  # a zigzag of two radii round the beacon
    >>> tags = np.column_stack([4 + radius * np.cos(angles), 1.5 + radius * np.sin(angles), np.full(40, 0.3)])
    >>> ranges = np.linalg.norm(tags - [4.0, 1.5, 1.2], axis=1) + 0.2
    >>> bias, std = estimate_bias(tags, ranges, anchor_z=1.2)
    >>> round(bias, 3), std < 0.01
    (0.2, True)
    """
    positions, ranges = _checked(positions, ranges, 0.0, lines_allowed=True)
    model = _Ranges(positions, ranges, anchor_z, bias=True)
    horizontal = np.sqrt(np.clip(ranges ** 2 - model.dz2, 0.0, None))
    plain = model.fit(np.r_[_linear_estimate(model.xy, horizontal), 0.0])
    res = model.residuals(plain.x)
    noise = max(1.4826 * float(np.median(np.abs(res - np.median(res)))), MIN_NOISE_M)
    fit = model.fit(plain.x, loss="huber", f_scale=HUBER_SIGMAS * noise)
    res = model.residuals(fit.x)
    sigma2 = float((res ** 2).sum() / max(len(res) - 3, 1))
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac) * sigma2
    return float(fit.x[2]), float(math.sqrt(max(covariance[2, 2], 0.0)))


def _checked(positions, ranges, bias_m: float, *, lines_allowed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The positions and the ranges less the bias, as arrays, once they are known to make a fit:
    N×3 and N, finite, enough of them, not along one line — positions along a straight line cannot
    tell the beacon from its mirror image across the line:

    >>> line = np.column_stack([np.arange(8.0), np.zeros(8), np.full(8, 0.8)])
    >>> try:
    ...     trilaterate(line, np.linalg.norm(line - [3.0, 2.0, 1.2], axis=1), anchor_z=1.2)
    ... except DegenerateGeometryError as refused:
    ...     print(refused.reason)
    straight-line trajectory
    """
    positions = np.asarray(positions, dtype=float)
    ranges = np.asarray(ranges, dtype=float) - bias_m
    if positions.ndim != 2 or positions.shape[1] != 3 or len(positions) != len(ranges):
        raise BimnavError(f"positions must be N×3 and ranges N, got {positions.shape} and {ranges.shape}")
    if len(positions) < MIN_POSITIONS:
        raise DegenerateGeometryError("too few positions", f"{len(positions)} < {MIN_POSITIONS}")
    if not np.isfinite(positions).all() or not np.isfinite(ranges).all():
        raise BimnavError("positions and ranges must be finite")
    spread = positions[:, :2] - positions[:, :2].mean(axis=0)
    singular = np.linalg.svd(spread, compute_uv=False)
    if singular[0] == 0 or (singular[-1] / singular[0] < 0.05 and not lines_allowed):
        raise DegenerateGeometryError("straight-line trajectory",
                                      "the positions lie on a line, which leaves a mirror solution")
    return positions, ranges


def _result(estimate: np.ndarray, anchor_z: float, res: np.ndarray, jacobian: np.ndarray, bearing: float,
            condition: float) -> Trilateration:
    """The fit with its covariance (the Jacobian's, scaled by the residuals' variance)."""
    sigma2 = float((res ** 2).sum() / max(len(res) - 2, 1))
    covariance = np.linalg.pinv(jacobian.T @ jacobian) * sigma2
    return Trilateration(float(estimate[0]), float(estimate[1]), float(anchor_z), covariance,
                         float(np.sqrt(np.mean(res ** 2))), float(np.abs(res).max()), bearing, condition, len(res))


def _linear_estimate(xy: np.ndarray, horizontal: np.ndarray) -> np.ndarray:
    """Eq. 4–6: d_i² − d_N² is linear in (x, y) once the last equation is subtracted."""
    last = xy[-1]
    a = 2.0 * (xy[:-1] - last)
    b = (xy[:-1] ** 2).sum(axis=1) - (last ** 2).sum() - horizontal[:-1] ** 2 + horizontal[-1] ** 2
    return np.linalg.pinv(a) @ b


MIRROR_COST_RATIO = 2.0  # the mirror image must fit this much worse for the estimate to stand


def _resolve_mirror(estimate, xy, model: _Ranges, loss, f_scale, prefer, *, settle: bool = False):
    """Reflect the estimate across the trajectory's main axis and fit from there too. If the mirror
    fits about as well, the trajectory cannot tell the two sides apart: keep the side the building
    allows (``prefer``), or refuse — or, to ``settle``, take the point between the two. Returns the
    estimate and, when it is such a point, the vector from one image to the other (else None)."""
    centre = xy.mean(axis=0)
    _, _, vt = np.linalg.svd(xy - centre, full_matrices=False)  # the axes only: not an N×N U
    axis = vt[0]
    offset = estimate - centre
    mirrored = centre + 2 * np.dot(offset, axis) * axis - offset
    other = model.fit(mirrored, loss=loss, f_scale=f_scale).x
    cost = float((model.residuals(estimate) ** 2).sum())
    other_cost = float((model.residuals(other) ** 2).sum())
    if other_cost < cost:
        estimate, other, cost, other_cost = other, estimate, other_cost, cost
    if np.linalg.norm(other - estimate) < 0.05 or other_cost > MIRROR_COST_RATIO * cost + 1e-9:
        return estimate, None
    if prefer is not None:
        ok, other_ok = prefer(*estimate), prefer(*other)
        if ok != other_ok:
            return (estimate if ok else other), None
    if settle:
        return (estimate + other) / 2, other - estimate
    raise DegenerateGeometryError(
        "mirror ambiguity",
        f"({estimate[0]:.2f}, {estimate[1]:.2f}) and its mirror ({other[0]:.2f}, {other[1]:.2f}) fit about as well")


def _bearing_spread_deg(xy: np.ndarray, beacon: np.ndarray) -> float:
    """The smallest arc that holds every bearing from the beacon to the positions."""
    bearings = np.sort(np.arctan2(xy[:, 1] - beacon[1], xy[:, 0] - beacon[0]))
    gaps = np.diff(np.concatenate([bearings, bearings[:1] + 2 * np.pi]))
    return float(np.degrees(2 * np.pi - gaps.max()))
