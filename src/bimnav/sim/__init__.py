"""The 2D digital twin built from a Building: robot, lidar, odometry, IMU, UWB radio, and the score
of a run against its truth."""

from bimnav.sim.scenario import as_built_world, demo_world, scenario_world
from bimnav.sim.scoring import TrialScore
from bimnav.sim.simulator import SensorSpec, Simulator
from bimnav.sim.world import Beacon, Box, SimWorld, Walker, build_world

__all__ = ["Beacon", "Box", "SensorSpec", "SimWorld", "Simulator", "TrialScore", "Walker", "as_built_world", "build_world",
           "demo_world", "scenario_world"]
