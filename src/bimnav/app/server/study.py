"""Study mode in the operator session (paper §3.3.3): the scenario's task, timed and scored (on the
twin's truth; on a real robot's estimate), every click of the participant logged
(:class:`bimnav.app.services.study.StudyLog`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from bimnav.app.services.study import StudyLog
from bimnav.building import Building
from bimnav.building.scenario import StudyTask
from bimnav.errors import BimnavError
from bimnav.navigation import Mode

if TYPE_CHECKING:
    from bimnav.app.server.session import OperatorSession
    from bimnav.grid import RoomTrail


@dataclass(frozen=True)
class StudyRun:
    """A task going on: who, in which mode, and the twin's clock and score when it started."""

    participant: str
    mode: Mode
    started_s: float
    crossings_before: int
    visited_before: int


class StudyMode:
    """Runs ``task`` (None: the building's scenario has none) for one participant at a time."""

    def __init__(self, session: OperatorSession, task: StudyTask | None):
        self.session = session
        self.task = task
        self.log = StudyLog()
        self.run: StudyRun | None = None

    def start(self, participant: str, mode: str | Mode) -> dict:
        """Flag the room to avoid, forget the coverage so far and start the clock."""
        if self.task is None:
            raise BimnavError("this building's scenario has no study task (the demo building has one)")
        session = self.session
        with session.lock:
            session.site.set_hazard(self.task.avoid)
            session.runtime.coverage.seen[:] = False
            score = _score(session)
            self.run = StudyRun(participant, Mode(mode), session.robot.time_s, score.hazard_crossings,
                                len(score.rooms_visited))
            session.bump()
            return {"task": describe(session.site.building, self.task), "participant": participant, "mode": self.run.mode}

    def click(self, name: str) -> bool:
        """Log a click on the control ``name``; False (and nothing logged) when no task is running."""
        with self.session.lock:
            run = self.run
            if run is None:
                return False
            self.log.click(run.participant, run.mode.value, self.session.robot.time_s - run.started_s, name)
            return True

    def finish(self) -> dict:
        """End the task: its completion time, explored area, hazard crossings and task rooms visited."""
        session = self.session
        with session.lock:
            if self.run is None or self.task is None:
                raise BimnavError("no study task is running")
            run, self.run = self.run, None
            elapsed = session.robot.time_s - run.started_s
            score = _score(session)
            visited = set(score.rooms_visited[run.visited_before:])
            results: dict[str, float] = {
                "completion_time_s": round(elapsed, 2),
                "explored_area_m2": round(session.runtime.coverage.explored_m2, 1),
                "hazard_crossings": score.hazard_crossings - run.crossings_before,
                "rooms_visited": sum(1 for room in self.task.visit if session.site.building.space(room).label in visited),
            }
            for name, value in results.items():
                self.log.result(run.participant, run.mode.value, elapsed, name, value)
            session.bump()
            return results | {"participant": run.participant, "mode": run.mode}


def describe(building: Building, task: StudyTask) -> str:
    """The task as a participant reads it: its rooms by their labels (the model names them by GlobalId)."""
    return task.describe(lambda room: building.space(room).label)


def _score(session: OperatorSession) -> RoomTrail:
    """The hazard crossings and rooms visited so far: by the twin's truth, or a real robot's estimate."""
    score = session.drive.score
    if score is None:
        raise BimnavError("this robot keeps no score of the rooms it enters: the study cannot run on it")
    return score
