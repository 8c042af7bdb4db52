"""The survey panel of the operator session: a whole-floor survey (:class:`bimnav.app.services.survey.SurveyRun`)
driven by the session's robot from where it stands, Stop, and Resume of a survey cut short (by Stop, or
by the server's process ending, when the site state is a file: ``serve --state``)."""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from bimnav.app.services.survey import SurveyRequest, SurveyRun
from bimnav.errors import BimnavError, BusyError
from bimnav.sim import TrialScore

if TYPE_CHECKING:
    import numpy as np

    from bimnav.app.services.robot_backends import Drive
    from bimnav.navigation import MissionRuntime, Site
    from bimnav.survey import SurveyPlan


class SurveyHost(Protocol):
    """What the survey panel reads of the operator session."""

    @property
    def lock(self) -> AbstractContextManager: ...

    site: Site
    drive: Drive
    seed: int

    @property
    def runtime(self) -> MissionRuntime: ...

    @property
    def moving(self) -> bool: ...

    def bump(self) -> None: ...


class SurveyPanel:
    """The survey going on, stopped or last ended (:attr:`run`)."""

    def __init__(self, host: SurveyHost):
        self.host = host
        self.run: SurveyRun | None = None

    @property
    def running(self) -> bool:
        return self.run is not None and self.run.running

    @property
    def state_file(self) -> Path | None:
        """The site state's file (None: the site state is in memory, and nothing outlives the server)."""
        path = self.host.site.store.path
        return None if path == ":memory:" else Path(path)

    def start(self, request: SurveyRequest, *, plan: SurveyPlan | None = None,
              seen: Callable[[], np.ndarray] | None = None) -> None:
        """Start ``request``'s survey from where the robot stands (on ``plan``, when it is made already);
        refused (:class:`BusyError`) while the robot is on a mission or a survey. With ``seen`` (the floor a
        fleet has seen together) it is a robot's part of a fleet's survey, whose record is the fleet's: the
        part keeps none of its own (no progress, log or run in the site state)."""
        host = self.host
        with host.lock:
            if self.running or host.moving:
                raise BusyError("the robot is busy (a mission or a survey is under way): Stop it first")
            drive = host.drive  # a simulated robot's truth scores it; a real one has none
            state = None if seen is not None else self.state_file
            survey = SurveyRun(host.site, host.runtime, _in_session(request, state, host.seed),
                               start=host.runtime.poses.pose(),
                               score=drive.score if isinstance(drive.score, TrialScore) else None, plan=plan, seen=seen)
            self.run = survey
            survey.step()  # the first leg is planned now: a stop that cannot be reached says so at once
            host.bump()

    def resume(self) -> None:
        """Go on with the survey the site state holds as cut short: its rooms not yet seen."""
        held = self.host.site.store.survey_progress()
        if held is None:
            raise BimnavError("the site state holds no survey cut short to resume")
        plan = held["plan"]
        self.start(SurveyRequest(rooms=tuple(plan["rooms"]), coverage=plan["coverage"], dock=plan["dock"], resume=True))

    def stop(self) -> None:
        """The operator's Stop: the survey is kept as cut short, to resume."""
        if self.running and self.run is not None:
            self.run.stop()
            self.host.bump()

    def step(self) -> None:
        """After the session's control tick."""
        survey = self.run
        if survey is None or not survey.running:
            return
        survey.step()
        if survey.result is not None:
            self.host.bump()

    def status(self) -> dict:
        """The survey going on, stopped or last ended, and the one the site state holds as cut short."""
        with self.host.lock:
            held = self.host.site.store.survey_progress()
            cut_short = None
            if held is not None and not self.running:
                plan = held["plan"]
                cut_short = {"rooms": len(plan["rooms"]), "done": len(held["done"]), "coverage": plan["coverage"],
                             "dock": self.host.site.building.space(plan["dock"]).label}
            return {"survey": None if self.run is None else self.run.status(), "cut_short": cut_short}


def _in_session(request: SurveyRequest, state: Path | None, seed: int) -> SurveyRequest:
    """The request as the session drives it: on the session's site state and robot, its seed for the tour."""
    if request.world is not None:
        raise BimnavError("a survey from the server drives in the server's world (serve --world)")
    return replace(request, state=state, seed=seed)
