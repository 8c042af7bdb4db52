"""The registry of recovery conditions and actions: functions by name, each registered once, the policy
table's rows checked against the names, and the runtime calling a row's functions by name."""

from __future__ import annotations

import pytest

from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.navigation import GroundTruthPose, MissionConfig, MissionRuntime, MissionState, RecoveryPolicy, Site
from bimnav.navigation.recovery import Recovery
from bimnav.navigation.recovery_registry import ACTIONS, CONDITIONS, Registry
from bimnav.sim import Simulator, build_world
from small_buildings import two_rooms


def test_a_function_is_found_by_the_name_it_was_registered_under_once():
    registry = Registry("condition")

    @registry.register("always", "it always holds")
    def always(runtime, row, tick):
        return True

    assert registry["always"] is always and "always" in registry and "never" not in registry
    assert list(registry) == ["always"] and registry.describe() == {"always": "it always holds"}
    with pytest.raises(BimnavError, match="'always' is registered already"):
        registry.register("always", "again")(always)
    with pytest.raises(BimnavError, match="condition 'never' is not one of always"):
        registry["never"]


def test_the_built_in_names_are_those_of_the_documented_table_and_rows_are_checked_against_them():
    built_in = [name for name in CONDITIONS if not name.startswith("test_")]  # not those this module adds
    assert built_in == ["lost", "found_again", "arrived", "blocked", "no_progress"]
    assert [name for name in ACTIONS if not name.startswith("test_")] == ["spin", "replan", "succeed", "detour"]
    for row in RecoveryPolicy().rows:
        assert callable(CONDITIONS[row.condition]) and callable(ACTIONS[row.action])
    with pytest.raises(BimnavError, match="recovery condition 'stuck' is not one of lost, found_again"):
        Recovery("stuck", "detour")
    with pytest.raises(BimnavError, match="recovery action 'wait' is not one of spin, replan"):
        Recovery("blocked", "wait")


CALLS: list[tuple[str, float]] = []
if "test_past_two_seconds" not in CONDITIONS:  # registered once, whatever imports this module

    @CONDITIONS.register("test_past_two_seconds", "the robot's clock is past 2 s")
    def _past_two_seconds(runtime, row, tick):
        CALLS.append(("condition", tick.time_s))
        return tick.time_s > 2.0

    @ACTIONS.register("test_give_up", "fail, saying when")
    def _give_up(runtime, row, tick):
        CALLS.append(("action", tick.time_s))
        runtime.fail(f"given up at {tick.time_s:.2f} s")


@pytest.mark.parametrize("start_x", [1.0, 2.0])
def test_the_runtime_runs_the_functions_a_row_names_in_every_moving_tick(start_x):
    site = Site(two_rooms())
    grid = site.grid("L0")
    sim = Simulator(build_world(site.building, grid), Pose2D(start_x, 2.0, 0.0), robot=site.robot)
    policy = RecoveryPolicy((Recovery("test_past_two_seconds", "test_give_up", then="end_tick"),))
    runtime = MissionRuntime(site, grid, sim, GroundTruthPose(sim), config=MissionConfig(recovery=policy))
    CALLS.clear()
    runtime.move("East", mode="basic")
    report = runtime.run(max_time_s=30.0)
    conditions = [t for kind, t in CALLS if kind == "condition"]
    assert report.outcome == MissionState.FAILED
    # checked at every tick from the first, the action run once, at the first tick past 2 s
    assert conditions[0] == pytest.approx(0.0, abs=1e-9) and len(conditions) == round(conditions[-1] / runtime.dt_s) + 1
    assert [t for kind, t in CALLS if kind == "action"] == [conditions[-1]] and 2.0 < conditions[-1] <= 2.0 + runtime.dt_s
    assert report.reason == f"given up at {conditions[-1]:.2f} s"
