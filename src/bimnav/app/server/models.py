"""What the operator API takes and gives: every request and response body, as pydantic models.

They are the API's contract (OpenAPI at /openapi.json, read at /docs): positions are world
metres, headings radians, times seconds. A field marked *absent when unknown* is left out of the
JSON rather than sent as null (the estimator's figures for a robot steered on the truth, a
survey's result before it has one).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field, model_validator
from pydantic.json_schema import SkipJsonSchema

from bimnav.navigation import Localization, MissionState, Mode
from bimnav.semantic.weights import TERMS

Finite = Annotated[float, Field(allow_inf_nan=False)]  # JSON as Python reads it allows NaN and Infinity
Metres = Finite
Point = tuple[float, float]  # [x, y], world metres
Ring = list[Point]  # a closed ring of points, the first repeated last
Outline = list[Ring]  # the exterior rings of a footprint (one per polygon of it)


def _unknown(value: object) -> bool:
    return value is None


def absent_when_unknown(description: str):
    """A field that is left out of the JSON while it is None."""
    return Field(None, exclude_if=_unknown, description=description + " (absent when unknown)")


class Problem(BaseModel):
    """Why a request was refused, in one line."""

    detail: str


class Health(BaseModel):
    """How the server's start goes: ``ready`` once the building is read and the robot started (before, the
    page and this answer only: ``reading`` the building, ``starting`` the robot, or ``failed``)."""

    phase: Literal["reading", "starting", "ready", "failed"]
    ready: bool
    message: str
    elapsed_s: float = Field(description="seconds since the server started listening")


# -- requests ----------------------------------------------------------------------------------------
class GoalRequest(BaseModel):
    goal: str | None = Field(None, description="a room: GlobalId, Name or LongName (semantic mode)")
    goal_xy: tuple[Metres, Metres] | None = Field(None, description="a point on the map, metres (basic mode)")

    @property
    def target(self) -> str | tuple[float, float] | None:
        """The point when one is given, else the room, else None."""
        if self.goal_xy is not None:
            return (float(self.goal_xy[0]), float(self.goal_xy[1]))
        return self.goal or None


class PlanRequest(GoalRequest):
    mode: Mode = Mode.SEMANTIC
    via: list[str] = Field(default_factory=list, description="rooms to pass through, in order (hybrid mode)")

    @model_validator(mode="after")
    def _has_a_goal(self) -> PlanRequest:
        if self.goal_xy is None and not self.goal:
            raise ValueError("give a goal: a room (goal) or a point (goal_xy)")
        return self

    @property
    def target(self) -> str | tuple[float, float]:
        """The point when one is given, else the room (one of them is: see the validator)."""
        target = super().target
        assert target is not None
        return target


class MoveRequest(GoalRequest):
    """No goal: move along the plan; a goal: plan to it and move (while moving: turn to it at once)."""

    mode: Mode | None = None


class HazardRequest(BaseModel):
    room: str = Field(..., description="GlobalId, Name or LongName")
    flagged: bool = True


class DoorRequest(BaseModel):
    door: str = Field(..., description="the door's GlobalId")
    closed: bool = True


class WeightsRequest(BaseModel):
    weights: dict[str, float] = Field(..., description=f"any of {', '.join(TERMS)}")


class PoseRequest(BaseModel):
    x: Metres | None = Field(None, description="where the robot is, world metres")
    y: Metres | None = None
    yaw: Finite | None = Field(None, description="its heading, radians (none: keep the estimate's)")
    relocalize: bool = Field(False, description="instead: search the whole storey for the robot")


class LocateRequest(BaseModel):
    id: str = Field(..., min_length=1, max_length=64, description="the beacon, as the robot hears it")
    room: str | None = Field(None, description="the room it stands in, if known: the robot drives there and "
                                                "looks for it inside only")
    height_m: Metres | None = Field(None, ge=0.0, le=50.0,
                                    description="its mounting height (default: the equipment register's)")


class StoreyRequest(BaseModel):
    storey: str = Field(..., description="storey GlobalId or name")


class StudyStart(BaseModel):
    participant: str = Field(..., min_length=1, max_length=64)
    mode: Mode


class StudyClick(BaseModel):
    name: str = Field(..., min_length=1, max_length=64, description="the control clicked")


# -- the live state ----------------------------------------------------------------------------------
class Pose(BaseModel):
    x: float
    y: float
    yaw: float = Field(..., description="radians")


class RobotPose(Pose):
    """Where the robot believes it is (what it steers on), and how fast it goes."""

    speed: float = Field(..., description="metres per second")


class LocalizationState(BaseModel):
    """What the robot steers on, how it is doing, and (the robot being simulated) its true pose."""

    source: Localization
    # never null on the wire, only absent: the schema says a Pose (or a number) where there is one
    truth: Pose | SkipJsonSchema[None] = absent_when_unknown("the simulated robot's true pose (a real robot "
                                                             "has none)")
    error_m: float | SkipJsonSchema[None] = absent_when_unknown("distance between the estimate and the truth")
    dead_reckoning: bool | None = absent_when_unknown("steering on odometry alone (near glass)")
    lost: bool | None = absent_when_unknown("the filter has lost the robot")
    kidnaps: int | None = absent_when_unknown("how often the robot was found elsewhere than believed")
    jumps_rejected: int | None = absent_when_unknown("filter jumps the bridge did not follow")


class RobotLinkState(BaseModel):
    """Which robot the session drives, and whether it still speaks."""

    kind: Literal["twin", "ros2", "nav2"] = Field(..., description="twin: the simulator in process; ros2: a robot "
                                                                    "on the ROS 2 wire; nav2: a robot running Nav2")
    silent: bool = Field(..., description="no odometry or scan from the robot for 1 s: its mission is paused")
    reason: str | None = absent_when_unknown("why the robot counts as silent")


class InterruptedMission(BaseModel):
    """The mission that was running when the server stopped (read back from ``--state``): it did not end."""

    goal: str = Field(..., description="where it was going: the room's label, or the point")
    mode: Mode


class MissionProgress(BaseModel):
    state: MissionState
    reason: str | None = Field(..., description="why it failed or stopped")
    room: str | None = Field(..., description="the label of the room the robot is in")
    next_door: str | None = Field(..., description="the label of the next door on the route")
    remaining_m: float
    storey: str | None = Field(..., description="the storey the robot is on (GlobalId)")
    awaiting_operator: bool = Field(..., description="a hand-over waits: carry the robot as the reason says, then "
                                                     "POST /api/mission/continue")
    mode: Mode
    interrupted: InterruptedMission | SkipJsonSchema[None] = absent_when_unknown(
        "the mission cut short by a restart of the server, until the next one starts")


class Labelled(BaseModel):
    id: str = Field(..., description="GlobalId")
    label: str = Field(..., description="the building-wide name shown to the operator")


class StoreyChange(BaseModel):
    """After ``rooms[step]`` the robot takes a stair, ramp or lift (``kind``; ``handover``: an operator
    carries it) from its landing ``start`` on one storey to ``end`` on another."""

    step: int
    connector: str = Field(..., description="the stair's, ramp's or lift's GlobalId (or site id)")
    kind: Literal["stair", "ramp", "lift", "handover"]
    label: str
    from_storey: str
    to_storey: str
    from_storey_name: str
    to_storey_name: str
    start: Point
    end: Point


class Route(BaseModel):
    """The semantic route: rooms and the doors between them (``rooms[i]``, ``doors[i]``, ``rooms[i+1]``)."""

    rooms: list[Labelled]
    doors: list[Labelled]
    waypoints: list[Point]
    waypoint_kinds: list[Literal["room", "door_before", "door", "door_after", "connector_start", "connector_end"]]
    total_weight: float
    weights: dict[str, float] = Field(..., description="the total weight by cost term")
    hazards_touched: list[str] = Field(..., description="GlobalIds of flagged rooms the route enters")
    length_m: float
    notes: list[str]
    storey_changes: list[StoreyChange] = Field(..., description="where the route changes storeys, in order")


class SurveyState(BaseModel):
    """An active survey round one beacon: listening → surveying → done | failed."""

    beacon: str
    phase: Literal["listening", "surveying", "done", "failed"]
    reason: str | None
    ranges: int = Field(..., description="ranges gathered so far")
    x: float | None = absent_when_unknown("the beacon's position found")
    y: float | None = absent_when_unknown("the beacon's position found")
    std_x: float | None = absent_when_unknown("its standard deviation, metres")
    std_y: float | None = absent_when_unknown("its standard deviation, metres")
    windows: int | None = absent_when_unknown("detection windows that fixed it")


class State(BaseModel):
    """The robot, the mission and the route, as the GUI shows them (also over the /ws WebSocket)."""

    time_s: float = Field(..., description="the robot's clock")
    robot: RobotPose
    localization: LocalizationState
    link: RobotLinkState
    mission: MissionProgress
    route: Route | None
    survey: SurveyState | None
    version: int = Field(..., description="bumped whenever the plan or the site changes: refetch the views")
    loop_rate_hz: float = Field(..., description="the control loop's rate over the last second")


class StoreyState(State):
    storey: str = Field(..., description="the storey now shown and driven, GlobalId")


class PathView(BaseModel):
    points: list[Point] = Field(..., description="the metric path the robot follows, every 4th point")
    version: int


class Trail(BaseModel):
    points: list[Point] = Field(..., description="where the robot believes it has been")


# -- the building and the site ---------------------------------------------------------------------
class MapDoor(BaseModel):
    id: str
    name: str
    label: str = Field(..., description="the building-wide name shown to the operator")
    centre: Point
    width_m: float
    spaces: list[str] = Field(..., description="GlobalIds of the rooms it joins")
    closed: bool


class StoreyRef(BaseModel):
    id: str
    name: str


class SiteMap(BaseModel):
    """What to draw of the storey shown: walls, glass, columns, doors; and the storeys to choose from."""

    building: str
    storey: str
    bounds: tuple[float, float, float, float] = Field(..., description="x_min, y_min, x_max, y_max")
    walls: list[Outline]
    glass: list[Outline] = Field(..., description="glass walls and windows")
    columns: list[Outline]
    doors: list[MapDoor]
    storeys: list[StoreyRef] = Field(..., description="the storeys that have rooms")


class Room(BaseModel):
    id: str
    name: str = Field(..., description="IFC's Name (often a room number)")
    long_name: str = Field(..., description="IFC's LongName (often the room's name)")
    label: str
    storey: str | None
    area_m2: float
    materials: list[str] = Field(..., description="materials of its walls")
    glazed: float = Field(..., description="the glazed fraction of its walls")
    interior: Point = Field(..., description="a point well inside it")
    outline: Outline
    hazard: bool = Field(..., description="flagged as a construction zone")
    derived: bool = Field(..., description="derived from the walls and doors (the model has no IfcSpace there)")
    scan_age_s: float | None = Field(..., description="since it was last scanned (null: never)")
    assets: list[str] = Field(..., description="ids of the assets located in it")


class Rooms(BaseModel):
    rooms: list[Room] = Field(..., description="every room of the building (or of the storey asked for), by label")
    version: int


class Weights(BaseModel):
    weights: dict[str, float] = Field(..., description=f"the weight of each term: {', '.join(TERMS)}")
    profile: str


class WeightsChanged(BaseModel):
    weights: dict[str, float] = Field(..., description=f"the weight of each term: {', '.join(TERMS)}")


class HazardChanged(BaseModel):
    room: str = Field(..., description="GlobalId")
    hazard: bool


class DoorChanged(BaseModel):
    door: str = Field(..., description="GlobalId")
    closed: bool


# -- beacons -----------------------------------------------------------------------------------------
class Asset(BaseModel):
    """A located piece of equipment (its UWB beacon), from the site state."""

    id: str
    x: float
    y: float
    z: float
    std_x: float
    std_y: float
    space: str | None = Field(..., description="GlobalId of its room")
    detections: int
    updated_s: float
    room: str | None = Field(..., description="label of its room")


class HeardBeacon(BaseModel):
    id: str
    ranges: int = Field(..., description="ranges heard")
    last_range_m: float
    last_heard_s: float
    height_m: float | None = Field(..., description="its mounting height from the equipment register")
    asset: Asset | None = Field(..., description="where it was located, once it was")


class Beacons(BaseModel):
    beacons: list[HeardBeacon]
    assets: list[Asset] = Field(..., description="the assets located on the storey shown")
    survey: SurveyState | None
    uwb_bias_m: float = Field(..., description="the tag's range bias the surveys correct")


# -- the study ---------------------------------------------------------------------------------------
class StudyView(BaseModel):
    task: str | None = Field(..., description="the scenario's task (null: the building has none)")
    running: bool
    participant: str | None
    mode: Mode | None


class StudyStarted(BaseModel):
    task: str
    participant: str
    mode: Mode


class StudyClickLogged(BaseModel):
    logged: bool = Field(..., description="false when no task is running")


class StudyResults(BaseModel):
    completion_time_s: float
    explored_area_m2: float
    hazard_crossings: int
    rooms_visited: int = Field(..., description="rooms of the task visited")
    participant: str
    mode: Mode
