"""The UWB radio model: what a two-way-ranging tag hears from a beacon.

A range is the true distance plus the device's constant bias and Gaussian noise, plus a uniform NLOS
bias where a wall or a box blocks the line of sight (the signal goes through or around), plus, now and
then, an outlier; now and then a reading is lost (a dropout). The numbers are ``SensorSpec.uwb_*``
(``sim/simulator.py``), chosen after the real logs in ``shared/uwb``.

The simulator hears one beacon at a time (:func:`uwb_reading`, its draws one by one among the
simulator's other draws); a recorded drive is heard again many readings at once (:func:`uwb_readings`,
each draw a vector). Both add the same terms in the same order (:func:`measured_range`); they draw from
the generator in different patterns, so each keeps its own stream.

    >>> import numpy as np
    >>> from bimnav.sim.simulator import SensorSpec
    >>> quiet = SensorSpec(uwb_noise_m=0.0, uwb_outlier_p=0.0, uwb_dropout_p=0.0)
    >>> uwb_reading(5.0, False, quiet, np.random.default_rng(0))
    5.2
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from bimnav.sim import _raycast

if TYPE_CHECKING:
    from bimnav.sim.simulator import SensorSpec
    from bimnav.sim.world import SimWorld

Range = TypeVar("Range", float, np.ndarray)


def measured_range(true_range_m: Range, noise_m: Range, nlos_m: Range, outlier_m: Range, sensors: SensorSpec) -> Range:
    """The range a reading reports (m): the true range, the device bias, the noise, the NLOS bias and
    the outlier's excess (0 where none), added in this order (scalars or arrays alike)."""
    return true_range_m + sensors.uwb_bias_m + noise_m + nlos_m + outlier_m


def uwb_reading(true_range_m: float, blocked: bool, sensors: SensorSpec, rng: np.random.Generator) -> float | None:
    """One reading of one beacon at ``true_range_m`` (m), None where it drops out. Its draws, one value
    each, in this order: the dropout, the noise, the NLOS bias (only where ``blocked``), whether it is an
    outlier, the outlier's excess (only where it is one)."""
    if rng.random() < sensors.uwb_dropout_p:
        return None
    noise = rng.normal(0.0, sensors.uwb_noise_m)
    nlos = rng.uniform(*sensors.uwb_nlos_bias_m) if blocked else 0.0
    outlier = rng.uniform(*sensors.uwb_outlier_m) if rng.random() < sensors.uwb_outlier_p else 0.0
    return measured_range(true_range_m, noise, nlos, outlier, sensors)


def uwb_readings(true_range_m: np.ndarray, blocked: np.ndarray, sensors: SensorSpec, rng: np.random.Generator, *,
                 nlos_share: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` readings at once: ``(kept, measured)``, whether each was heard (not dropped) and its range
    (m). ``nlos_share``: a clear line taken as blocked with this probability (people, equipment). Its
    draws, ``n`` values each, in this order: the dropouts, the noise, the NLOS share, the NLOS biases,
    the outliers, their excesses."""
    n = len(true_range_m)
    kept = rng.random(n) >= sensors.uwb_dropout_p
    noise = rng.normal(0.0, sensors.uwb_noise_m, n)
    blocked = np.asarray(blocked, dtype=bool) | (rng.random(n) < nlos_share)
    low, high = sensors.uwb_nlos_bias_m
    nlos = np.where(blocked, rng.uniform(low, high, n), 0.0)
    outlier = np.where(rng.random(n) < sensors.uwb_outlier_p, rng.uniform(*sensors.uwb_outlier_m, n), 0.0)
    return kept, measured_range(np.asarray(true_range_m, dtype=float), noise, nlos, outlier, sensors)


def radio_paths(world: SimWorld, tag_m: tuple[float, float, float],
                beacons_local: np.ndarray | None = None) -> tuple[list[float], np.ndarray]:
    """Per beacon of ``world``, in its order: the true distance from the tag at ``tag_m`` (world frame,
    m) and whether a wall or a box blocks the line between them. ``beacons_local``: the beacons in the
    world's grid frame (N×3), where the caller keeps them."""
    if beacons_local is None:
        beacons_local = np.array([(*world.local(b.position_m[0], b.position_m[1]), b.position_m[2])
                                  for b in world.beacons], dtype=np.float64).reshape(-1, 3)
    tx, ty = world.local(tag_m[0], tag_m[1])
    blocked = _raycast.lines_blocked(world.heights, tx, ty, tag_m[2], beacons_local, world.resolution_m)
    return [math.dist(tag_m, b.position_m) for b in world.beacons], blocked
