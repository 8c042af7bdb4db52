"""Driving a route across storeys: its legs (one per storey), the phases of each change between two,
and putting the robot on the next storey (:mod:`bimnav.navigation.storeys` has the parts).

The runtime drives each leg like any path; at its end the driver steps through the change's phases
(robot time; a hand-over waits for the operator's Continue), then has the robot put on the next
storey at the connection's landing (the :class:`StoreySwitch`) and gives the next leg's path.
"""

from __future__ import annotations

from typing import Literal

from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import OccupancyGrid
from bimnav.navigation.cascade import MetricPath, PlanningGrid
from bimnav.navigation.config import StoreyChangeConfig
from bimnav.navigation.robot_interface import PoseSource
from bimnav.navigation.route_planners import Plan, leg_path
from bimnav.navigation.site import Site
from bimnav.navigation.storeys import Leg, Phase, StoreySwitch, landing_pose, phases
from bimnav.semantic import StoreyChange

Step = Literal["waiting", "next_phase", "done"]


class StoreyChangeDriver:
    """The legs of the route being driven and the change of storeys going on, starting on ``storey``;
    ``switch`` None: this robot drives one storey, and a route across storeys is refused."""

    def __init__(self, building: Building, config: StoreyChangeConfig, switch: StoreySwitch | None, storey: str):
        self.building, self.config, self.switch = building, config, switch
        self.legs: tuple[Leg, ...] = ()
        self.leg = 0  # the leg being driven
        self._phases: list[Phase] = []  # what is left of the change of storeys going on
        self._phase_since_s = 0.0
        self._continued = False
        self.held = False  # the change waits, its phase starting again once let go (a fleet's lift car waiting)
        self.storeys: list[str] = [storey]  # the storeys driven on this mission, in order
        self.connectors: list[str] = []  # the connections taken between them
        self.explored_before_m2 = 0.0  # on the storeys left behind

    def new_mission(self, storey: str) -> None:
        """A mission starts on ``storey``: no change going on, no storeys driven yet but this one."""
        self._phases = []
        self.held = False
        self.storeys, self.connectors = [storey], []

    def drive(self, legs: tuple[Leg, ...]) -> None:
        """Drive ``legs`` (none: a route on one storey, or a path given), from the first."""
        self.legs, self.leg = legs, 0

    @property
    def change_ahead(self) -> StoreyChange | None:
        """The change of storeys that ends the leg being driven (None: the leg ends at the goal)."""
        return self.legs[self.leg].change if self.leg < len(self.legs) else None

    def leg_goal_xy(self, goal_xy: tuple[float, float] | None) -> tuple[float, float] | None:
        """Where the leg being driven ends: the landing of the stair, ramp or lift that ends it, or the
        mission's ``goal_xy``."""
        change = self.change_ahead
        return change.start_xy if change is not None else goal_xy

    # -- the change going on -------------------------------------------------------------------------
    def begin(self, change: StoreyChange, now_s: float) -> str:
        """At the landing: start taking ``change``; returns what its first phase is."""
        self._phases = list(phases(change, self.building, self.config))
        self._phase_since_s, self._continued, self.held = now_s, False, False
        return self._phases[0].what

    @property
    def phase(self) -> str:
        """What the phase going on is."""
        return self._phases[0].what

    @property
    def awaiting_operator(self) -> bool:
        """Whether the phase going on waits for the operator (a hand-over)."""
        return bool(self._phases) and self._phases[0].duration_s is None

    def continue_handover(self) -> None:
        self._continued = True

    def advance(self, now_s: float) -> Step:
        """Let the phase going on run to ``now_s``: still ``waiting``, on to the ``next_phase``, or
        ``done`` (the robot is to be put on the next storey)."""
        phase = self._phases[0]
        if self.held:
            self._phase_since_s = now_s
            return "waiting"
        done = self._continued if phase.duration_s is None else now_s - self._phase_since_s >= phase.duration_s
        if not done:
            return "waiting"
        self._phases.pop(0)
        self._phase_since_s = now_s
        return "next_phase" if self._phases else "done"

    # -- onto the next storey ------------------------------------------------------------------------
    def put_robot(self, site: Site, yaw_rad: float) -> tuple[OccupancyGrid, Pose2D, PoseSource]:
        """Have the robot put at the landing on the next storey, heading ``yaw_rad``: that storey's grid,
        the robot's pose there and its new pose source. Raises :class:`BimnavError` where it cannot be."""
        change = self.change_ahead
        if change is None or self.switch is None:
            raise BimnavError("no change of storeys is going on")
        grid = site.grid(change.to_storey)
        pose = landing_pose(grid, change.end_xy, site.robot, yaw_rad)
        return grid, pose, self.switch(grid, pose)

    def landed(self, explored_m2: float) -> StoreyChange:
        """The robot is on the next storey, having explored ``explored_m2`` on the one it left: count
        the change taken and go on to the next leg; returns the change."""
        change = self.change_ahead
        assert change is not None
        self.explored_before_m2 += explored_m2
        self.storeys.append(change.to_storey)
        self.connectors.append(change.connector if change.kind != "handover" else f"handover:{change.connector}")
        self.leg += 1
        return change

    def leg_path(self, planning: PlanningGrid, pose: Pose2D) -> MetricPath:
        """The path of the leg being driven, on its storey's ``planning`` grid, from ``pose``."""
        return leg_path(self.legs[self.leg], self.building, planning, pose)

    def refusal(self, plan: Plan) -> str | None:
        """Why ``plan`` cannot be driven (None: it can): a route across storeys for a robot that
        drives one."""
        if not plan.legs or self.switch is not None:
            return None
        change = plan.legs[0].change
        assert change is not None and plan.route is not None
        how = "an operator's hand-over" if change.kind == "handover" else f"the {change.kind}"
        return (f"the route to {plan.route.room_labels[-1]} goes from {change.from_storey_name} to "
                f"{change.to_storey_name} by {how} {change.label}, and this robot drives one storey: "
                f"send it to {plan.route.room_labels[change.step]} and change storeys there")
