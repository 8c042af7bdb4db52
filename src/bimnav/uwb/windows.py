"""From a stream of ranges to beacon estimates: spike gating, windows, and detections."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from bimnav.uwb.trilateration import DegenerateGeometryError, Trilateration, fit_all, trilaterate

MIN_STEP_M = 0.10  # the paper's: positions at least 10 cm apart
WINDOW_SIZE = 70  # the paper's: 70 positions per window
SPIKE_TOLERANCE_M = 0.3
SPIKE_NEIGHBOURS = 5  # a range is judged against this many on either side


@dataclass(frozen=True)
class Detection:
    """A beacon found: the robust fit over all its ranges, with what says how good the data were.

    ``x_m``/``y_m`` come from :func:`~bimnav.uwb.trilateration.fit_all` over every range that passed
    the spike gate. ``windows`` are the paper's detections (70 spaced positions each) that held;
    ``detections`` counts them. ``covariance`` (2×2, m²) and ``std_*`` are the whole fit's: they grow
    with a poor geometry, with a bias that may be off, and span a mirror image that fits about as well."""

    beacon_id: str
    x_m: float
    y_m: float
    z_m: float
    detections: int
    std_x_m: float
    std_y_m: float
    covariance: np.ndarray
    windows: tuple[Trilateration, ...] = field(repr=False, default=())
    # "windows": one or more windows of usable geometry held; "whole log": none did (a straight
    # flight, a hover, a narrow view in each), so only the whole fit speaks — the data were poor
    quality: str = "windows"
    residual_rms_m: float = 0.0
    noise_m: float = 0.0  # the range noise σ the whole fit judged the ranges by
    ranges_used: int = 0
    ranges_gated: int = 0  # dropped by the spike gate (a range that changed faster than the tag moved)
    ranges_downweighted: int = 0  # beyond the Huber threshold: kept, weighted down
    mirror: bool = False  # a mirror image of the estimate fits about as well (the covariance spans both)
    windows_rejected: dict[str, int] = field(default_factory=dict)  # reason → windows refused
    bias_m: float = 0.0  # the tag's range bias used: the one given, or the one estimated
    bias_std_m: float | None = None  # the estimated bias's standard deviation; None when it was given

    def report(self) -> dict:
        """The quality figures as plain JSON: what was used, what was gated, and why."""
        return {"quality": self.quality, "windows_used": self.detections,
                "windows_rejected": dict(sorted(self.windows_rejected.items())),
                "ranges_used": self.ranges_used,
                "ranges_gated": {"range spike": self.ranges_gated} if self.ranges_gated else {},
                "ranges_downweighted": self.ranges_downweighted, "noise_m": round(self.noise_m, 4),
                "residual_rms_m": round(self.residual_rms_m, 4), "mirror_ambiguity": self.mirror,
                "bias_m": round(self.bias_m, 4),
                "bias_std_m": None if self.bias_std_m is None else round(self.bias_std_m, 4),
                "covariance": np.round(self.covariance, 6).tolist()}


def gate_spikes(positions: np.ndarray, ranges: np.ndarray, *, tolerance_m: float = SPIKE_TOLERANCE_M,
                neighbours: int = SPIKE_NEIGHBOURS) -> np.ndarray:
    """A mask of ranges to keep: a range cannot change by more than the tag moved (plus noise).

    Each range is judged against its ``neighbours`` on either side, and kept when it agrees with
    most of them: a spike, or an NLOS stretch about as long as that or shorter, disagrees with the rest, whichever
    sample it falls on (judged against the last range kept, one long first range would have had
    every later one thrown out)."""
    n = len(ranges)
    agree, judged = np.zeros(n), np.zeros(n)
    for offset in range(1, min(neighbours, n - 1) + 1):
        moved = np.linalg.norm(positions[offset:] - positions[:-offset], axis=1)
        ok = np.abs(ranges[offset:] - ranges[:-offset]) <= moved + tolerance_m
        agree[offset:] += ok
        agree[:-offset] += ok
        judged[offset:] += 1
        judged[:-offset] += 1
    return (agree * 2 > judged) | (judged == 0)


def windows_of(positions: np.ndarray, ranges: np.ndarray, *, min_step_m: float = MIN_STEP_M,
               size: int = WINDOW_SIZE) -> list[tuple[np.ndarray, np.ndarray]]:
    """Consecutive windows of ``size`` samples whose tag positions are at least ``min_step_m`` apart."""
    return _cut(*_spaced(positions, ranges, min_step_m), size)


def _cut(positions: np.ndarray, ranges: np.ndarray, size: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Spaced samples cut into consecutive windows of ``size`` (a last, shorter one left out)."""
    return [(positions[i:i + size], ranges[i:i + size]) for i in range(0, len(ranges) - size + 1, size)]


def locate(
    beacon_id: str,
    positions: np.ndarray,
    ranges: np.ndarray,
    *,
    anchor_z: float,
    bias_m: float | None = 0.0,
    loss: str = "soft_l1",
    min_step_m: float = MIN_STEP_M,
    window_size: int = WINDOW_SIZE,
    prefer: Callable[[float, float], bool] | None = None,
    rejected: Counter | None = None,
) -> Detection | None:
    """One beacon from one stream of samples (N×3 tag positions, N ranges): see :func:`locate_streams`."""
    return locate_streams(beacon_id, [(positions, ranges)], anchor_z=anchor_z, bias_m=bias_m, loss=loss,
                          min_step_m=min_step_m, window_size=window_size, prefer=prefer, rejected=rejected)


def locate_streams(
    beacon_id: str,
    streams: Sequence[tuple[np.ndarray, np.ndarray]],
    *,
    anchor_z: float,
    bias_m: float | None = 0.0,
    loss: str = "soft_l1",
    min_step_m: float = MIN_STEP_M,
    window_size: int = WINDOW_SIZE,
    prefer: Callable[[float, float], bool] | None = None,
    rejected: Counter | None = None,
) -> Detection | None:
    """A beacon from every stream of samples heard from it (one per run and tag: a window never spans
    two). Each stream is spike-gated (:func:`gate_spikes`) and cut into the paper's windows, which
    are trilaterated alone (with ``loss``) and kept where their geometry holds; the position is the
    robust fit over all the gated ranges of all streams at once (:func:`~bimnav.uwb.trilateration.fit_all`),
    so a beacon that the paper's plain least squares can place is placed, however few windows hold,
    and :attr:`Detection.quality` says when none did. None only when even that fit cannot be made
    (fewer than six positions, all at one spot).

    ``bias_m`` is the tag's range bias (``bimnav uwb-calibrate``); None: not known, so estimated from
    these ranges (:func:`~bimnav.uwb.trilateration.estimate_bias`) and used for the windows and the
    fit alike (:attr:`Detection.bias_m`, :attr:`Detection.bias_std_m`).

    Reasons for rejected windows, and ``range spike`` per range gated, are counted in ``rejected``.
    """
    rejected = rejected if rejected is not None else Counter()
    kept_positions, kept_ranges, spaced, gated = [], [], [], 0
    for positions, ranges in streams:
        positions, ranges = np.asarray(positions, dtype=float), np.asarray(ranges, dtype=float)
        keep = gate_spikes(positions, ranges)
        gated += int((~keep).sum())
        kept_positions.append(positions[keep])
        kept_ranges.append(ranges[keep])
        spaced.append(_spaced(positions[keep], ranges[keep], min_step_m))
    independent = sum(len(r) for _, r in spaced)
    rejected["range spike"] += gated
    all_positions = np.vstack(kept_positions) if kept_positions else np.zeros((0, 3))
    all_ranges = np.concatenate(kept_ranges) if kept_ranges else np.zeros(0)
    try:
        whole = fit_all(all_positions, all_ranges, anchor_z=anchor_z, bias_m=bias_m, prefer=prefer,
                        independent=independent)
    except DegenerateGeometryError as exc:
        rejected[f"whole log: {exc.reason}"] += 1
        return None
    estimates, mine = _window_estimates(spaced, window_size, anchor_z=anchor_z, bias_m=whole.bias_m, loss=loss,
                                        prefer=prefer)
    rejected.update(mine)
    fit = whole.fit
    covariance = fit.covariance
    std = np.sqrt(np.clip(np.diag(covariance), 0, None))
    return Detection(beacon_id, fit.x_m, fit.y_m, fit.z_m, len(estimates), float(std[0]), float(std[1]),
                     np.atleast_2d(covariance), tuple(estimates), "windows" if estimates else "whole log",
                     fit.residual_rms_m, whole.noise_m, fit.n_used, gated, whole.downweighted, whole.mirror,
                     dict(mine), whole.bias_m, whole.bias_std_m if bias_m is None else None)


def _window_estimates(spaced: list[tuple[np.ndarray, np.ndarray]], window_size: int, *, anchor_z: float,
                      bias_m: float, loss: str, prefer: Callable[[float, float], bool] | None
                      ) -> tuple[list[Trilateration], Counter]:
    """Each stream's windows trilaterated alone: the estimates whose geometry holds, and the reasons the
    others were refused, counted."""
    estimates: list[Trilateration] = []
    refused: Counter = Counter()
    for positions, ranges in spaced:
        for window_positions, window_ranges in _cut(positions, ranges, window_size):
            try:
                estimates.append(trilaterate(window_positions, window_ranges, anchor_z=anchor_z, bias_m=bias_m,
                                             loss=loss, prefer=prefer))
            except DegenerateGeometryError as exc:
                refused[exc.reason] += 1
    return estimates, refused


def _spaced(positions: np.ndarray, ranges: np.ndarray, min_step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The samples whose tag positions are at least ``min_step_m`` from the one kept before."""
    chosen: list[int] = []
    last_x = last_y = math.nan
    for i, (x, y) in enumerate(positions[:, :2].tolist()):  # floats: a NumPy call per sample costs 10×
        if not chosen or math.hypot(x - last_x, y - last_y) >= min_step_m:
            chosen.append(i)
            last_x, last_y = x, y
    return positions[chosen], ranges[chosen]


def combine(beacon_id: str, estimates: Sequence[Trilateration]) -> Detection:
    """The median of the window estimates; spread from the median absolute deviation."""
    xy = np.array([[e.x_m, e.y_m] for e in estimates])
    centre = np.median(xy, axis=0)
    mad = np.median(np.abs(xy - centre), axis=0) * 1.4826
    if len(estimates) == 1:
        std = np.array(estimates[0].std_m)
        covariance = estimates[0].covariance
    else:
        inliers = np.all(np.abs(xy - centre) <= 3 * np.maximum(mad, 0.02), axis=1)
        covariance = np.cov(xy[inliers].T) if inliers.sum() > 2 else np.diag(mad ** 2)
        std = np.sqrt(np.clip(np.diag(covariance), 0, None))
    return Detection(beacon_id, float(centre[0]), float(centre[1]), estimates[0].z_m, len(estimates),
                     float(std[0]), float(std[1]), np.atleast_2d(covariance), tuple(estimates),
                     residual_rms_m=float(np.median([e.residual_rms_m for e in estimates])))


def calibrate_bias(positions: np.ndarray, ranges: np.ndarray, anchor_positions: np.ndarray) -> float:
    """The tag's constant range bias: the median of range − true distance over beacons at known positions.

    ``anchor_positions`` holds, per sample, the known 3-D position of the beacon it ranged to.
    """
    errors = np.asarray(ranges) - np.linalg.norm(np.asarray(positions) - np.asarray(anchor_positions), axis=1)
    if not len(errors):
        raise DegenerateGeometryError("no ranges", "no sample of the calibration beacons")
    return float(np.median(errors))


def ellipse(covariance: np.ndarray, sigma: float = 1.0) -> tuple[float, float, float]:
    """Semi-axes (m) and orientation (rad) of the ``sigma`` uncertainty ellipse of a 2×2 covariance."""
    values, vectors = np.linalg.eigh(np.asarray(covariance, dtype=float))
    values = np.clip(values, 0, None)
    return (sigma * math.sqrt(values[1]), sigma * math.sqrt(values[0]), math.atan2(vectors[1, 1], vectors[0, 1]))
