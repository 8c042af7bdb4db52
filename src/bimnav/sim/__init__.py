"""The 2D digital twin built from a Building: robot, lidar, odometry, IMU, UWB radio."""

from bimnav.sim.robot import RobotSpec, SensorSpec, Simulator
from bimnav.sim.scenario import demo_world
from bimnav.sim.world import Beacon, Box, SimWorld, Walker, build_world

__all__ = ["Beacon", "Box", "RobotSpec", "SensorSpec", "SimWorld", "Simulator", "Walker", "build_world", "demo_world"]
