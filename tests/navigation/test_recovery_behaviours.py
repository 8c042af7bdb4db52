"""The built-in recoveries as functions of the runtime, the row and the tick: the timers of
``blocked`` and ``no_progress`` against times worked out by hand, ``lost`` / ``found_again``, the
detours counted up to ``max_detours``, and ``succeed`` at a landing starting the change of storeys."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from bimnav.geometry import Pose2D
from bimnav.navigation import recovery_behaviours as behaviours
from bimnav.navigation.config import MissionConfig
from bimnav.navigation.following import ProgressChecker, Steering
from bimnav.navigation.mission_records import TickRecord
from bimnav.navigation.mission_state import MissionState, MissionStateMachine
from bimnav.navigation.recovery import Recovery, RecoveryPolicy
from bimnav.navigation.recovery_behaviours import ACTIONS, CONDITIONS, RecoveryMemory, Timer


def fake_runtime(**parts) -> SimpleNamespace:
    runtime = SimpleNamespace(memory=RecoveryMemory(ProgressChecker(0.5)), machine=MissionStateMachine(),
                              config=MissionConfig(), replans=0, **parts)
    runtime.fail = lambda reason: runtime.machine.fail(reason)
    return runtime


def test_a_timer_counts_from_the_first_tick_a_condition_holds_and_restarts_when_it_stops():
    timer = Timer()
    held = [timer.held_s(h, t) for h, t in ((False, 0.0), (True, 1.0), (True, 2.5), (False, 3.0), (True, 4.0))]
    assert held == [0.0, 0.0, 1.5, 0.0, 0.0] and timer.since_s == 4.0
    timer.reset()
    assert timer.since_s is None


@pytest.mark.parametrize(("after_s", "first_held_s"), [(0.0, 1.0), (2.0, 3.0), (2.2, 3.5)])
def test_blocked_holds_once_the_robot_has_been_held_for_after_s(after_s, first_held_s):
    blocked_from = 1.0
    runtime = fake_runtime(steering=lambda tick: Steering(0.0, 0.0, tick.time_s >= blocked_from))
    row = Recovery("blocked", "detour", after_s=after_s)
    times = [i * 0.5 for i in range(12)]
    holds = [CONDITIONS["blocked"](runtime, row, TickRecord(t, Pose2D(0, 0, 0), None)) for t in times]
    assert [t for t, h in zip(times, holds) if h][0] == first_held_s and all(holds[times.index(first_held_s):])


def test_no_progress_holds_after_after_s_within_the_radius_and_not_once_the_robot_moves_on():
    runtime = fake_runtime()
    row = Recovery("no_progress", "detour", after_s=10.0)
    check = CONDITIONS["no_progress"]
    assert not any(check(runtime, row, TickRecord(t, Pose2D(0.1 * (t % 2), 0, 0), None)) for t in range(10))
    assert check(runtime, row, TickRecord(10.0, Pose2D(0.4, 0, 0), None))
    assert not check(runtime, row, TickRecord(11.0, Pose2D(0.6, 0, 0), None))  # 0.6 m on: a new anchor


def test_lost_and_found_again_read_the_localizer_and_the_memory_of_being_lost():
    runtime = fake_runtime(poses=SimpleNamespace(lost=True))
    tick = TickRecord(0.0, Pose2D(0, 0, 0), None)
    row = Recovery("lost", "spin")
    assert CONDITIONS["lost"](runtime, row, tick) and not CONDITIONS["found_again"](runtime, row, tick)
    runtime.memory.lost_since_s = 3.0
    runtime.poses.lost = False
    assert not CONDITIONS["lost"](runtime, row, tick) and CONDITIONS["found_again"](runtime, row, tick)


@pytest.mark.parametrize("max_detours", [0, 2])
def test_detours_are_counted_per_mission_and_past_max_detours_the_mission_fails(max_detours, monkeypatch):
    rejoined = []
    monkeypatch.setattr(behaviours, "rejoin", lambda runtime, tick, failure: rejoined.append(failure))
    runtime = fake_runtime()
    runtime.config = MissionConfig(recovery=RecoveryPolicy(max_detours=max_detours))
    runtime.machine.start()
    for _ in range(max_detours + 1):
        ACTIONS["detour"](runtime, Recovery("blocked", "detour"), TickRecord(0.0, Pose2D(0, 0, 0), None))
    assert runtime.replans == max_detours and len(rejoined) == max_detours
    assert (runtime.machine.state, runtime.machine.reason) == (
        MissionState.FAILED, "the way stays blocked by an obstacle that is not in the BIM")


def test_succeed_at_the_goal_ends_the_mission_and_at_a_landing_starts_the_change():
    stops = []
    for change, expected in ((None, MissionState.SUCCEEDED), ("a lift", MissionState.CHANGING_STOREY)):
        driver = SimpleNamespace(change_ahead=change, begin=lambda change, now_s: f"calling {change} at {now_s}")
        runtime = fake_runtime(robot=SimpleNamespace(stop=lambda: stops.append(1)), storey_change=driver)
        runtime.machine.start()
        ACTIONS["succeed"](runtime, Recovery("arrived", "succeed"), TickRecord(7.0, Pose2D(0, 0, 0), None))
        assert runtime.machine.state == expected
    assert runtime.machine.reason == "calling a lift at 7.0" and len(stops) == 2
