"""What the survey's endpoints take and give (``/api/survey``), as pydantic models (see :mod:`.models` for
the conventions)."""

from __future__ import annotations

from pydantic import BaseModel, Field

from bimnav.app.server.models import Finite


class SurveyStart(BaseModel):
    """A whole-floor survey, from where the robot stands and back to its dock."""

    rooms: list[str] = Field(default_factory=list, max_length=10_000,
                             description="rooms by GlobalId, Name or LongName (none: every room of the storey)")
    storey: str | None = Field(None, description="the storey to survey (by default the dock's: the robot's)")
    stale_hours: Finite | None = Field(None, gt=0, description="only the rooms not scanned for this many hours")
    coverage: Finite = Field(0.9, gt=0, le=1, description="the share of each room's free floor the lidar must see")
    dock: str | None = Field(None, description="where the survey ends (a room; by default the model's start room)")
    robot: str | list[str] | None = Field(
        None, description="who drives it: a robot's id (by default the first robot's), any (the free robot whose tour "
                          "is cheapest from where it stands), all (split across the free robots, each from where it "
                          "stands and back there), or a list of robots' ids to split it across")


class SurveyRoom(BaseModel):
    id: str
    label: str
    coverage: float = Field(description="the share 0–1 of its free floor seen")
    done: bool = Field(description="seen to the target")
    reason: str = Field(description="why its viewpoint was not reached or it cannot be (empty: nothing wrong)")


class SurveyProgress(BaseModel):
    state: str = Field(description="RUNNING, STOPPED (by the operator: Resume goes on) or ENDED")
    dock: str
    coverage_target: float
    stop: int = Field(description="the stop being driven to, 1-based")
    stops: int
    room: str | None = Field(description="the room of that stop (none: the dock)")
    rooms_done: int
    rooms_left: int
    elapsed_s: float
    time_left_s: float | None = Field(description="estimated from the stops so far (none before the first)")
    rooms: list[SurveyRoom]
    result: dict | None = Field(description="the survey's result once ended, as `bimnav survey --json` prints it")


class CutShort(BaseModel):
    """A survey the site state holds as cut short (stopped, or the server's process ended): Resume goes on."""

    rooms: int
    done: int = Field(description="rooms seen to the target before it was cut short")
    coverage: float
    dock: str


class SurveyPart(BaseModel):
    robot: str
    survey: SurveyProgress | None = Field(description="its part, as it goes (its rooms' shares: seen by the fleet)")


class FleetSurveyView(BaseModel):
    """A survey split across robots: each robot's part, and once every part has ended, the run's record."""

    robots: list[str]
    state: str = Field(description="RUNNING, or ENDED once every part has ended (or been stopped)")
    parts: list[SurveyPart]
    result: dict | None = Field(description="the run's record once ended, as `bimnav survey --robots N --json` prints it")
    run: int | None = Field(description="its number in the site state (none: a site state in memory, or not ended)")


class SurveyView(BaseModel):
    robot: str = Field(description="the robot whose survey `survey` is")
    survey: SurveyProgress | None = Field(description="the survey going on, stopped or last ended in this server")
    cut_short: CutShort | None = Field(description="the survey the site state holds as cut short, if any")
    fleet: FleetSurveyView | None = Field(description="the survey split across robots going on, or the last")


class SurveyGiven(SurveyView):
    robots: list[str] = Field(description="the robots that took the survey (more than one: it is split across them)")


class SurveyRunView(BaseModel):
    """One survey run kept in the site state (its record never rewritten)."""

    run: int
    started_s: float = Field(description="Unix time")
    finished_s: float
    outcome: str | None = Field(description="none: a record that does not say (written by an older bimnav)")
    dock: str | None
    rooms: int = Field(description="rooms it was asked")
    reached: int = Field(description="rooms seen to their target")
    distance_m: float | None
    log: str | None = Field(description="its MCAP log's file name, beside the site state (none: in memory)")


class SurveyRuns(BaseModel):
    runs: list[SurveyRunView]


class ChangeView(BaseModel):
    """One change between two runs, as ``bimnav changes --json`` gives it, with its footprint's outline."""

    kind: str
    status: str = Field(description="new, still or resolved")
    element: str | None
    footprint_wkt: str | None
    asset: str | None
    room: str | None
    evidence: dict
    outline: list[list[tuple[float, float]]] = Field(description="the footprint's exterior rings (empty: none)")
    at: tuple[float, float] | None = Field(description="a point on the footprint (none: no footprint)")


class Changes(BaseModel):
    since: int
    until: int
    changes: list[ChangeView]
