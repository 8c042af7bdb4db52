"""The values a mission hands on: what one control tick knows, and the report of how a mission went."""

from __future__ import annotations

from dataclasses import dataclass

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import LaserScan
from bimnav.navigation.following import Steering
from bimnav.navigation.mission_state import MissionState

Goal = str | tuple[float, float]  # a room (GlobalId, Name or LongName) or a point on the map


@dataclass(frozen=True)
class MissionReport:
    """What the runtime knows of how a mission went (its own view: no truth in it)."""

    outcome: MissionState
    reason: str
    sim_time_s: float
    wall_time_s: float
    explored_area_m2: float
    replans: int
    storeys: tuple[str, ...] = ()  # the storeys driven on, in order (GlobalIds)
    connectors: tuple[str, ...] = ()  # the stairs, ramps and lifts taken between them (ids), ``handover:`` if carried


@dataclass
class TickRecord:
    """What one control period knows, filled in as the pipeline needs it."""

    time_s: float  # the robot's clock
    pose: Pose2D
    scan: LaserScan | None  # a sweep new this period, or None
    steering: Steering | None = None
