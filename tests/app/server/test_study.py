"""The study panel over the narrow host it reads (no operator session): starting a task flags the room
to avoid and forgets the coverage so far; finishing scores the run from the rooms entered since."""

from __future__ import annotations

import threading

import pytest

from bimnav.app.server.study import StudyMode
from bimnav.building.scenario import StudyTask
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.grid import RoomTrail
from bimnav.navigation import GroundTruthPose, MissionRuntime, Site
from bimnav.sim import Simulator, build_world
from small_buildings import two_rooms


class Host:
    def __init__(self):
        self.lock = threading.RLock()
        self.site = Site(two_rooms())
        grid = self.site.grid("L0")
        self.sim = Simulator(build_world(self.site.building, grid), Pose2D(1.0, 2.0, 0.0), robot=self.site.robot)
        self.runtime = MissionRuntime(self.site, grid, self.sim, GroundTruthPose(self.sim))
        self.room_score = RoomTrail(self.runtime.rooms, lambda: self.site.conditions.hazards)
        self.bumps = 0

    def bump(self):
        self.bumps += 1


@pytest.mark.parametrize("crossings", [1, 3])
def test_a_task_run_forgets_the_coverage_so_far_and_counts_only_what_came_after_it_began(crossings):
    host = Host()
    study = StudyMode(host, StudyTask(("E",), "E", "W"))
    for _ in range(15):  # look round the West room first
        host.runtime.tick()
        host.sim.advance(host.runtime.dt_s)
    assert host.runtime.coverage.explored_m2 > 1.0
    host.room_score.observe(Pose2D(6.0, 2.0, 0.0))  # East, before the run: not the run's
    host.room_score.observe(Pose2D(1.0, 2.0, 0.0))
    started = study.start("p1", "semantic")
    assert started["task"] == "Visit East; do not enter East; return to West; 15 minutes at most."
    assert host.runtime.coverage.explored_m2 == 0.0 and "E" in host.site.conditions.hazards
    assert study.click("move") and study.log.rows[-1][:5] == ("p1", "semantic", 0.0, "click", "move")
    for _ in range(crossings):
        host.room_score.observe(Pose2D(6.0, 2.0, 0.0))
        host.room_score.observe(Pose2D(1.0, 2.0, 0.0))
    host.sim.advance(2.0)
    results = study.finish()
    # by hand: the crossings since the start, into the one room of the task to visit
    assert results["hazard_crossings"] == crossings and results["rooms_visited"] == 1
    assert results["completion_time_s"] == pytest.approx(2.0, abs=0.01) and host.bumps == 2
    with pytest.raises(BimnavError, match="no study task is running"):
        study.finish()
    assert not study.click("move")
