"""What a lidar has seen of the floor: the cells its beams crossed."""

from __future__ import annotations

import numpy as np

from bimnav.grid import _kernels
from bimnav.grid.frame import GridFrame


def mark_seen(seen: np.ndarray, free: np.ndarray, frame: GridFrame, x_m: float, y_m: float,
              angles_rad: np.ndarray, ranges_m: np.ndarray, max_range_m: float) -> np.ndarray:
    """Mark in ``seen`` the ``free`` cells crossed by beams from world point ``(x, y)`` along world
    angles, each up to its return (or ``max_range_m``); return the flat indices (in ``seen``) of the
    cells that were new, in the order the beams reached them."""
    marked = np.empty(seen.size, np.int64)
    count = _kernels.mark_seen_kernel(seen, free, x_m - frame.origin_x_m, y_m - frame.origin_y_m,
                                      frame.resolution_m, np.ascontiguousarray(angles_rad, dtype=float),
                                      np.ascontiguousarray(ranges_m, dtype=float), max_range_m, marked)
    return marked[:count]
