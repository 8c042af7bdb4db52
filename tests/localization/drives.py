"""A mission on the demo building steered on the simulator's truth while a pose source localizes beside it."""

from __future__ import annotations

from bimnav.geometry import Pose2D
from bimnav.navigation import MissionRuntime, Site
from bimnav.sim import Simulator, demo_world

START = Pose2D(2.0, 12.0, 0.0)


def drive_on_truth(building, seed, pose_source, on_tick, *, goal="CORRIDOR EST"):
    """A mission steered on the simulator's truth, while ``pose_source`` localizes from the sensors."""
    grid = pose_source.grid
    sim = Simulator(demo_world(building, grid), START, seed=seed)

    class Truth:
        lost = False

        def update(self, robot):
            pose_source.update(robot)

        def pose(self):
            return sim.true_pose()

        def set_path(self, points):
            pose_source.set_path(points)

    runtime = MissionRuntime(Site(building), grid, sim, Truth())
    runtime.move(goal)
    runtime.run(max_time_s=300, on_tick=lambda rt: on_tick(sim, rt))
    return sim
