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


class SurveyView(BaseModel):
    survey: SurveyProgress | None = Field(description="the survey going on, stopped or last ended in this server")
    cut_short: CutShort | None = Field(description="the survey the site state holds as cut short, if any")
