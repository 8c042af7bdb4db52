"""The passages of a floor too narrow for two robots to meet in: doors, narrow corridors, tight spots.

A cell of free floor is *wide* where a disc of diameter ``pass_width_m`` that stands wholly on free
floor covers it (the morphological opening of the free floor by that disc, from two Euclidean
distance transforms); the free cells no such disc covers are *narrow*. Each connected stretch of narrow
floor, grown by ``buffer_m`` (a robot must be wholly out of a passage before another comes in, and
two passages closer than twice that are one), is one passage, labelled 1, 2, …; a robot crossing it
holds it (:mod:`bimnav.navigation.traffic`).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bimnav.errors import GridError


def narrow_passages(free: np.ndarray, resolution_m: float, *, pass_width_m: float, robot_radius_m: float = 0.0,
                    buffer_m: float = 0.0, narrow: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """The passages of the ``free`` floor (a boolean grid of ``resolution_m`` cells) narrower than
    ``pass_width_m`` (m): an int32 grid of passage labels (0 off every passage), and how many. Only
    narrow cells a robot's centre can stand on (``robot_radius_m`` from every wall) make a passage: the
    corners of a room, which no disc reaches into, are too close to its walls for that. ``narrow``
    adds cells known to be narrow (the openings of doors narrower than ``pass_width_m``: in a thin
    wall, discs from both sides reach into a door's opening).

    A corridor 1 m wide between two rooms is one passage; the rooms, 3 m wide, are not:

    >>> free = np.zeros((20, 60), bool)
    >>> free[2:18, 2:20] = free[2:18, 40:58] = True    # two rooms, 1.6 m across (cells of 0.1 m)
    >>> free[8:18, 20:40] = True                        # a corridor 1 m wide joins them
    >>> labels, count = narrow_passages(free, 0.1, pass_width_m=1.2, robot_radius_m=0.25)
    >>> count, bool(labels[12, 30]), bool(labels[5, 10]), bool(labels[5, 50])
    (1, True, False, False)
    """
    if resolution_m <= 0 or pass_width_m <= 0 or buffer_m < 0:
        raise GridError(f"narrow passages need a positive resolution and passing width and a buffer ≥ 0, got "
                        f"{resolution_m!r} m, {pass_width_m!r} m and {buffer_m!r} m")
    free = np.asarray(free, bool)
    radius = pass_width_m / 2 / resolution_m
    # from a cell's centre to a wall cell's face: the distance less half a cell
    clearance = ndimage.distance_transform_edt(free) - 0.5
    centres = clearance >= radius  # where a disc of the passing width stands on free floor ...
    # ... and what it covers: within its radius of such a centre
    wide = ndimage.distance_transform_edt(~centres) <= radius if centres.any() else np.zeros_like(free)
    tight = free & ~wide & (clearance * resolution_m >= robot_radius_m)
    if narrow is not None:
        tight |= free & np.asarray(narrow, bool)
    if buffer_m > 0 and tight.any():
        tight = free & (ndimage.distance_transform_edt(~tight) * resolution_m <= buffer_m)
    labels, count = ndimage.label(tight, structure=np.ones((3, 3), bool))
    return labels.astype(np.int32), int(count)
