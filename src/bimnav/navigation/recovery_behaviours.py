"""The built-in recovery conditions and actions, registered by name for the policy table
(:mod:`bimnav.navigation.recovery`) to refer to; each is a function of the runtime, the table's row
and the tick going on (:class:`bimnav.navigation.mission.TickRecord`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from bimnav.errors import GridError, NoPathError
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.following import ProgressChecker
from bimnav.navigation.obstacles import detour
from bimnav.navigation.recovery_registry import ACTIONS, CONDITIONS

if TYPE_CHECKING:
    from bimnav.navigation.mission import MissionRuntime, TickRecord
    from bimnav.navigation.recovery import Recovery

__all__ = ["ACTIONS", "CONDITIONS", "RecoveryMemory", "Timer"]


@dataclass
class Timer:
    """How long a condition has held: ``held_s`` from the first tick it held; reset when it stops."""

    since_s: float | None = field(default=None)

    def held_s(self, holds: bool, now_s: float) -> float:
        if not holds:
            self.since_s = None
            return 0.0
        if self.since_s is None:
            self.since_s = now_s
        return now_s - self.since_s

    def reset(self) -> None:
        self.since_s = None


@dataclass
class RecoveryMemory:
    """What the recoveries remember from tick to tick: since when the robot is lost, how long it has
    been blocked, where it last made progress."""

    progress: ProgressChecker
    blocked: Timer = field(default_factory=Timer)
    lost_since_s: float | None = None

    def reset_motion(self) -> None:
        """A new path, or a pause ended: not blocked, not stuck."""
        self.blocked.reset()
        self.progress.reset()


# -- conditions -------------------------------------------------------------------------------------
@CONDITIONS.register("lost", "the localizer says it has lost the robot")
def lost(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> bool:
    return runtime.poses.lost


@CONDITIONS.register("found_again", "the localizer has found the robot again after losing it")
def found_again(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> bool:
    return runtime.memory.lost_since_s is not None


@CONDITIONS.register("arrived", "the robot is at the end of its path, having come along it")
def arrived(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> bool:
    return runtime.follower.arrived(tick.pose)


@CONDITIONS.register("blocked", "an obstacle on the path within the stop distance, or the collision monitor "
                                "holds the robot")
def blocked(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> bool:
    timer = runtime.memory.blocked
    held = timer.held_s(runtime.steering(tick).blocked, tick.time_s)
    return timer.since_s is not None and held >= row.after_s


@CONDITIONS.register("no_progress", "the robot has not moved progress_radius_m away from where it was")
def no_progress(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> bool:
    stalled = runtime.memory.progress.stalled_s(tick.pose, tick.time_s)
    return stalled is not None and stalled >= row.after_s


# -- actions ----------------------------------------------------------------------------------------
@ACTIONS.register("spin", "turn on the spot where nothing is near, so the localizer's search gets new views; "
                          "the mission fails after give_up_s")
def spin(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> None:
    memory = runtime.memory
    if memory.lost_since_s is None:
        memory.lost_since_s = tick.time_s
        runtime.machine.explain("localization lost: turning on the spot to find where it is")
    if row.give_up_s is not None and tick.time_s - memory.lost_since_s > row.give_up_s:
        memory.lost_since_s = None
        runtime.fail(f"localization lost for {row.give_up_s:.0f} s: set the robot's pose, or relocalize")
        return
    scan = runtime.last_scan
    clear = scan is not None and not np.any(scan.ranges_m < runtime.config.lost_clearance_m)
    runtime.robot.send_velocity(0.0, runtime.config.lost_spin_radps if clear else 0.0)


@ACTIONS.register("replan", "plan again from where the robot is to what the mission was asked for (or rejoin "
                            "its path)")
def replan(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> None:
    """Localized again, perhaps far from where the robot last thought it was: plan again from here to
    what the mission was asked for, or rejoin the path it was given."""
    runtime.memory.lost_since_s = None
    runtime.machine.explain("")
    runtime.memory.progress.reset()
    asked = runtime.asked
    if asked is not None:
        goal, mode, via = asked
        runtime.plan(goal, mode=mode, via=via)
        return
    rejoin(runtime, tick, "localized again, but no way back to the path from here")


@ACTIONS.register("succeed", "stop: the mission SUCCEEDED")
def succeed(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> None:
    runtime.robot.stop()
    change = runtime.storey_change.change_ahead
    if change is None:
        runtime.machine.succeed()
    else:  # at the landing: take the stair, ramp or lift
        runtime.machine.change_storey(runtime.storey_change.begin(change, tick.time_s))


@ACTIONS.register("detour", "remember what the lidar shows that the BIM lacks and follow the path round it")
def detour_round(runtime: MissionRuntime, row: Recovery, tick: TickRecord) -> None:
    runtime.memory.reset_motion()
    if runtime.replans >= runtime.config.recovery.max_detours:
        runtime.fail("the way stays blocked by an obstacle that is not in the BIM")
        return
    runtime.replans += 1
    rejoin(runtime, tick, "blocked by an obstacle that is not in the BIM, and no way around it")


def rejoin(runtime: MissionRuntime, tick: TickRecord, failure: str) -> None:
    """Follow the rest of the path from where the robot is, round what the lidar shows (see
    :func:`bimnav.navigation.obstacles.detour`); if there is no way, the mission fails with
    ``failure`` and why."""
    pose = tick.pose
    planning = runtime.planning_around_obstacles(pose, tick.scan)
    follower = runtime.follower
    try:
        start = planning.free_cell_near(pose.x_m, pose.y_m, "the robot")
        cells = detour(planning, follower.path.cells[follower.progress_index:], start,
                       runtime.leg_goal_xy() or tuple(follower.path.points[-1]))
    except (GridError, NoPathError) as exc:
        runtime.fail(f"{failure}: {exc}")
        return
    runtime.start_following(MetricPath(cells, runtime.grid.frame.to_world(cells), 0.0, 0))
