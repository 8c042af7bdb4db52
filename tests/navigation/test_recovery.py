"""The recovery policy is data: its rows, in their order and with their limits, are what the runtime does."""

from __future__ import annotations

import pytest

from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.navigation import GroundTruthPose, MissionConfig, MissionRuntime, MissionState, RecoveryPolicy, Site
from bimnav.navigation.recovery import DEFAULT_RECOVERIES, Recovery
from bimnav.sim import Box, Simulator, build_world
from small_buildings import two_rooms


def _runtime(policy: RecoveryPolicy = RecoveryPolicy(), boxes=()):
    site = Site(two_rooms())
    grid = site.grid()
    sim = Simulator(build_world(site.building, grid, boxes=boxes), Pose2D(1.0, 2.0, 0.0), seed=0)
    return sim, MissionRuntime(site, grid, sim, GroundTruthPose(sim), config=MissionConfig(recovery=policy))


def test_the_default_table_reads_in_the_order_it_is_checked():
    table = RecoveryPolicy().table().splitlines()
    assert [line.split()[0] for line in table[1:-1]] == ["lost", "found_again", "arrived", "blocked", "no_progress"]
    assert "2 s" in table[4] and "10 s" in table[5] and "60 s" in table[1]
    assert table[-1] == "at most 5 detours per mission"


def test_rows_from_a_file_are_checked_and_bad_ones_refused():
    policy = RecoveryPolicy.from_rows([{"condition": "arrived", "action": "succeed", "then": "end_tick"}])
    assert policy.rows == (Recovery("arrived", "succeed", then="end_tick"),)
    with pytest.raises(BimnavError, match="condition 'stuck' is not one of"):
        RecoveryPolicy.from_rows([{"condition": "stuck", "action": "detour"}])
    with pytest.raises(BimnavError, match="a recovery row"):
        RecoveryPolicy.from_rows([{"condition": "arrived", "do": "succeed"}])
    with pytest.raises(BimnavError, match="no row for 'jammed'"):
        RecoveryPolicy().changed("jammed", after_s=1.0)


def test_a_clear_way_succeeds_through_the_door():
    sim, runtime = _runtime()
    runtime.move("East")
    report = runtime.run(max_time_s=60)
    assert report.outcome is MissionState.SUCCEEDED and sim.collisions == 0
    assert runtime.room_at(*sim.true_pose().xy).id == "E"


def test_without_the_arrived_row_the_mission_never_ends_by_itself():
    rows = tuple(r for r in DEFAULT_RECOVERIES if r.condition != "arrived")
    _, runtime = _runtime(RecoveryPolicy(rows))
    runtime.move("East")
    report = runtime.run(max_time_s=30)
    assert report.outcome is MissionState.FAILED and report.reason == "not there after 30 s"


def test_a_blocked_doorway_spends_the_detours_the_policy_allows_then_fails():
    box = Box("crate", (4.0, 2.0), (0.6, 1.2), 1.0)  # fills the doorway: no way round
    for detours in (0, 2):
        _, runtime = _runtime(RecoveryPolicy(max_detours=detours), boxes=[box])
        runtime.move("East")
        report = runtime.run(max_time_s=120)
        assert report.outcome is MissionState.FAILED and report.replans <= detours
        assert "not in the BIM" in report.reason


def test_a_later_blocked_row_waits_longer_before_its_detour():
    box = Box("crate", (4.0, 2.0), (0.6, 1.2), 1.0)
    times = {}
    without_progress_checker = RecoveryPolicy(tuple(r for r in DEFAULT_RECOVERIES if r.condition != "no_progress"))
    for after in (2.0, 8.0):  # the two runs are the same until the first is held for 2 s
        sim, runtime = _runtime(without_progress_checker.changed("blocked", after_s=after), boxes=[box])
        runtime.move("East")
        while runtime.state is MissionState.MOVING and runtime.replans == 0 and sim.time_s < 60:  # till the detour
            runtime.tick()
            sim.advance(runtime.dt_s)
        times[after] = sim.time_s
    assert times[8.0] - times[2.0] == pytest.approx(6.0, abs=0.2)
