"""What a lidar has seen of the floor: the cells its beams crossed."""

from __future__ import annotations

import numpy as np

from bimnav.grid import _kernels
from bimnav.grid.frame import GridFrame


def mark_seen(seen: np.ndarray, free: np.ndarray, frame: GridFrame, x_m: float, y_m: float,
              angles_rad: np.ndarray, ranges_m: np.ndarray, max_range_m: float) -> int:
    """Mark in ``seen`` the ``free`` cells crossed by beams from world point ``(x, y)`` along world
    angles, each up to its return (or ``max_range_m``); return how many cells were new."""
    return int(_kernels.mark_seen_kernel(seen, free, x_m - frame.origin_x_m, y_m - frame.origin_y_m,
                                         frame.resolution_m, np.ascontiguousarray(angles_rad, dtype=float),
                                         np.ascontiguousarray(ranges_m, dtype=float), max_range_m))
