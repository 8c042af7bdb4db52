"""What watches the drive: the observers the runtime feeds each control tick's pose and lidar sweep.

The storey's own ones are built with it (:mod:`bimnav.navigation.storey_context`): the coverage
(:mod:`bimnav.navigation.coverage`), and, when asked for, the newly seen elements
(:mod:`bimnav.navigation.element_finder`) and the as-built deviations
(:mod:`bimnav.navigation.deviation_finder`). Others are attached to the runtime for as long as they
watch (:meth:`bimnav.navigation.mission.MissionRuntime.attach`): the active beacon survey
(:mod:`bimnav.navigation.beacon_survey`). Each writes what it finds through a method of the site.
"""

from __future__ import annotations

from typing import Protocol

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan


class DriveObserver(Protocol):
    """Takes in the drive one control tick at a time."""

    def observe(self, pose: Pose2D, scan: LaserScan | None, now_s: float) -> None:
        """The pose estimate at ``now_s`` (the runtime's clock) and the lidar sweep new since the last
        tick (None: no new one)."""

    def settle(self, now_s: float) -> None:
        """Bring what it found up to the last sweep (at the end of a survey, before it is read)."""
