"""What the fleet's part of the operator API takes and gives (:mod:`bimnav.app.server.routers.robots`)."""

from __future__ import annotations

from pydantic import BaseModel, Field
from pydantic.json_schema import SkipJsonSchema

from bimnav.app.server.models import MoveRequest, Point, Pose, State, absent_when_unknown
from bimnav.navigation import MissionState


class RobotProfile(BaseModel):
    """The robot profile a robot plans and drives with (``--robot-profile``)."""

    name: str
    length_m: float
    width_m: float
    max_speed_mps: float
    climbs: list[str] = Field(..., description="the storey changes it can take itself: lift, ramp, stair")


class FleetRobot(BaseModel):
    """One robot of the fleet, as the fleet panel shows it."""

    id: str = Field(..., description="the robot's id in the API: /api/robots/{id}/…")
    pose: Pose = Field(..., description="where the robot believes it is")
    storey: str | None = Field(..., description="the storey it is on (GlobalId)")
    status: MissionState
    reason: str | None = Field(..., description="why it waits, failed or stopped")
    room: str | None = Field(..., description="the label of the room it is in")
    mission: str | None = Field(..., description="where its mission goes: the room's label, or the point")
    silent: bool = Field(..., description="no data from the robot for 1 s: its mission is paused")
    last_heard_s: float | SkipJsonSchema[None] = absent_when_unknown(
        "seconds since the robot last spoke (0 for the simulated robot, which always does)")
    battery: float | SkipJsonSchema[None] = absent_when_unknown("its charge, 0 to 1")
    profile: RobotProfile
    path: list[Point] = Field(..., description="the metric path it follows, every 8th point")


class FleetView(BaseModel):
    robots: list[FleetRobot] = Field(..., description="in order: the first is the one /api/mission/… drives")


class MissionRequest(MoveRequest):
    """A mission for a robot of the fleet, or for ``any``: the free robot that does it cheapest."""

    robot: str = Field("any", description="a robot's id, or any (a room goal only)")


class MissionGiven(BaseModel):
    robot: str = Field(..., description="the robot that took the mission")
    state: State
