"""Study mode in the operator session (paper §3.3.3): the scenario's task, timed and scored (on the
twin's truth; on a real robot's estimate), every click of the participant logged
(:class:`bimnav.app.services.study.StudyLog`)."""

from __future__ import annotations

from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from bimnav.app.services.study import StudyLog
from bimnav.building import Building
from bimnav.building.scenario import StudyTask
from bimnav.errors import BimnavError
from bimnav.navigation import Mode

if TYPE_CHECKING:
    from bimnav.grid import RoomTrail
    from bimnav.navigation import MissionRuntime, Site


class StudyHost(Protocol):
    """What the study reads of the operator session: its lock, the site, the runtime of the storey
    shown, the score of the rooms the robot entered, and the bump that makes viewers refetch."""

    @property
    def lock(self) -> AbstractContextManager: ...

    site: Site

    @property
    def runtime(self) -> MissionRuntime: ...

    @property
    def room_score(self) -> RoomTrail | None: ...

    def bump(self) -> None: ...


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

    def __init__(self, host: StudyHost, task: StudyTask | None):
        self.host = host
        self.task = task
        self.log = StudyLog()
        self.run: StudyRun | None = None

    def start(self, participant: str, mode: str | Mode) -> dict:
        """Flag the room to avoid, forget the coverage so far and start the clock."""
        if self.task is None:
            raise BimnavError("this building's scenario has no study task (the demo building has one)")
        host = self.host
        with host.lock:
            host.site.set_hazard(self.task.avoid)
            host.runtime.forget_coverage()
            score = _score(host)
            self.run = StudyRun(participant, Mode(mode), host.runtime.robot.time_s, score.hazard_crossings,
                                len(score.rooms_visited))
            host.bump()
            return {"task": describe(host.site.building, self.task), "participant": participant, "mode": self.run.mode}

    def click(self, name: str) -> bool:
        """Log a click on the control ``name``; False (and nothing logged) when no task is running."""
        with self.host.lock:
            run = self.run
            if run is None:
                return False
            self.log.click(run.participant, run.mode.value, self.host.runtime.robot.time_s - run.started_s, name)
            return True

    def finish(self) -> dict:
        """End the task: its completion time, explored area, hazard crossings and task rooms visited."""
        host = self.host
        with host.lock:
            if self.run is None or self.task is None:
                raise BimnavError("no study task is running")
            run, self.run = self.run, None
            elapsed = host.runtime.robot.time_s - run.started_s
            score = _score(host)
            visited = set(score.rooms_visited[run.visited_before:])
            results: dict[str, float] = {
                "completion_time_s": round(elapsed, 2),
                "explored_area_m2": round(host.runtime.coverage.explored_m2, 1),
                "hazard_crossings": score.hazard_crossings - run.crossings_before,
                "rooms_visited": sum(1 for room in self.task.visit if host.site.building.space(room).label in visited),
            }
            for name, value in results.items():
                self.log.result(run.participant, run.mode.value, elapsed, name, value)
            host.bump()
            return results | {"participant": run.participant, "mode": run.mode}


def describe(building: Building, task: StudyTask) -> str:
    """The task as a participant reads it: its rooms by their labels (the model names them by GlobalId)."""
    return task.describe(lambda room: building.space(room).label)


def _score(host: StudyHost) -> RoomTrail:
    """The hazard crossings and rooms visited so far: by the twin's truth, or a real robot's estimate."""
    score = host.room_score
    if score is None:
        raise BimnavError("this robot keeps no score of the rooms it enters: the study cannot run on it")
    return score
