"""The runtime's policy in one place: rates, thresholds and limits, with their reasons (the
recovery table is :mod:`bimnav.navigation.recovery`'s)."""

from __future__ import annotations

from dataclasses import dataclass, field

from bimnav.navigation.controller import ControllerConfig
from bimnav.navigation.recovery import RecoveryPolicy
from bimnav.survey.viewpoints import SURVEY_RANGE_M


@dataclass(frozen=True)
class StoreyChangeConfig:
    """How long the parts of a change of storeys last (:mod:`bimnav.navigation.storeys`), in the twin
    and in what the operator is told to expect."""

    lift_call_s: float = 3.0  # pressing the call button (or calling it over the network)
    lift_wait_s: float = 10.0  # until the cab stands at the floor with its doors open
    lift_enter_s: float = 4.0
    lift_ride_s_per_m: float = 1.0  # a site lift's 1 m/s
    lift_leave_s: float = 4.0
    ramp_speed_mps: float = 0.4  # slower than on the flat: a slope, and its landings
    stair_speed_mps: float = 0.25  # a legged robot's pace on a flight


@dataclass(frozen=True)
class MissionConfig:
    control_rate_hz: float = 20.0
    room_scanned_share: float = 0.3  # a room counts as scanned once the lidar has seen this much of its floor …
    coverage_range_m: float = SURVEY_RANGE_M  # … within this range (farther, too sparse to judge what stands there)
    obstacle_memory_m: float = 3.0  # scan points this close that the BIM does not explain become obstacles
    obstacle_margin_m: float = 0.15
    # the most pose uncertainty the obstacle memory allows for, as standard deviations of position (m) and
    # heading (rad): a wall seen through that error is the wall. A localizer's own, when smaller, is taken
    # (the EKF's is cautious: 0.1-0.3 m where the estimate is 2-8 cm off), a source that says none is taken
    # to be this uncertain; more would hide a box standing near a wall
    pose_std: tuple[float, float] = (0.04, 0.015)
    progress_radius_m: float = 0.5  # the progress checker's: moving less than this is not progress
    # a localizer that has lost the robot: no driving on a pose nobody trusts — turn on the spot
    # (every 0.2 rad is a new view for the search) where nothing is this near
    lost_spin_radps: float = 0.4
    lost_clearance_m: float = 0.45
    recovery: RecoveryPolicy = field(default_factory=RecoveryPolicy)
    controller: ControllerConfig | None = None  # None: the defaults, for the site's robot
    storey_change: StoreyChangeConfig = field(default_factory=StoreyChangeConfig)

