"""A planar pose: position in metres, heading in radians."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Pose2D:
    """A pose in the plane of a storey: ``x_m``, ``y_m`` in metres, ``yaw_rad`` counter-clockwise from +x."""

    x_m: float
    y_m: float
    yaw_rad: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x_m, self.y_m)

    def heading(self) -> tuple[float, float]:
        """Unit vector the pose faces."""
        return (math.cos(self.yaw_rad), math.sin(self.yaw_rad))
