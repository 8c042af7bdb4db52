"""A differential-drive robot the size of a Clearpath Jackal, its sensors, and the simulator
that steps them: the first backend of :class:`bimnav.navigation.Robot`."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.errors import BimnavError
from bimnav.geometry import Pose2D
from bimnav.geometry.messages import ImuReading, LaserScan, ObstacleView, Odometry, UwbRange
from bimnav.sim import _raycast, radio
from bimnav.sim.world import SimWorld

if TYPE_CHECKING:
    from bimnav.sim.fleet import RobotBodies


@dataclass(frozen=True)
class SensorSpec:
    """Sensor rates and noise (the lidar's beams and range are the robot's); the glass model of the
    lidar (see ``_raycast.cast``); the UWB radio's numbers (``uwb_*``, the model in :mod:`bimnav.sim.radio`)."""

    lidar_rate_hz: float = 10.0
    lidar_noise_m: float = 0.01
    # True: the beams meet the walls' faces at the lidar's height (bimnav.sim.surfaces), as in the 3-D world
    # of export-gazebo; False: they stop where the grid's walls begin, the first occupied cell, as the map
    # the localizer reads has them (a wall 2.5-7.5 cm nearer than its face on a 5 cm grid)
    lidar_faces: bool = False
    # Glass: a pane seen within 12° of its normal reflects the beam back (a strong specular
    # return); at oblique incidence most of the beam is transmitted and the lidar sees through;
    # of the rest, most is mirrored (a phantom point behind the pane, where the mirror image of
    # what the reflected beam hit would be) and some comes back late by multipath — "sometimes
    # detecting the glass as an obstacle and other times ignoring it" (paper §4.2).
    glass_normal_incidence_deg: float = 12.0
    glass_normal_return_p: float = 0.9
    glass_oblique_pass_p: float = 0.75
    glass_spurious_spread: float = 0.8
    glass_mirror_p: float = 0.6
    depth_fov_deg: float = 87.0  # Realsense D435
    depth_beams: int = 29
    depth_range_m: float = 4.0
    odom_scale_error: float = 0.01
    odom_noise_mps: float = 0.01
    odom_turn_noise_radps: float = 0.01
    odom_slip_p: float = 0.002  # per control step: a wheel slips
    imu_bias_radps: float = 0.003
    imu_noise_radps: float = 0.005
    uwb_rate_hz: float = 10.0
    uwb_noise_m: float = 0.05
    uwb_bias_m: float = 0.2  # a constant TWR device bias (0.1–0.35 m in real logs)
    uwb_nlos_bias_m: tuple[float, float] = (0.1, 0.6)
    uwb_outlier_p: float = 0.03
    uwb_outlier_m: tuple[float, float] = (0.5, 3.0)  # an outlier's excess, uniform in this
    uwb_dropout_p: float = 0.05


@dataclass
class _State:
    x: float
    y: float
    yaw: float
    v: float = 0.0
    w: float = 0.0


@dataclass
class Simulator:
    """Deterministic under ``seed``; :meth:`advance` steps it as fast as the machine allows."""

    world: SimWorld
    start: Pose2D
    seed: int = 0
    robot: RobotSpec = JACKAL
    sensors: SensorSpec = field(default_factory=SensorSpec)
    physics_dt_s: float = 0.05

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        self.time_s = 0.0
        self._odom_scale = 1.0 + self.rng.normal(0.0, self.sensors.odom_scale_error)
        self.collisions = 0
        self.distance_m = 0.0
        self.bodies: RobotBodies | None = None  # the fleet's other robots, in this one's world (bimnav.sim.fleet)
        self._set_down(self.start)
        self._watchers: list[Callable[[Pose2D], None]] = []
        s = self.sensors
        self._lidar_angles = np.linspace(-math.pi, math.pi, self.robot.lidar_beams, endpoint=False)
        half = math.radians(s.depth_fov_deg) / 2
        self._depth_angles = np.linspace(-half, half, s.depth_beams)
        # the footprint's outline and inside, sampled every 5 cm, in the robot frame
        xs = np.linspace(-self.robot.length_m / 2, self.robot.length_m / 2, 11)
        ys = np.linspace(-self.robot.width_m / 2, self.robot.width_m / 2, 9)
        gx, gy = np.meshgrid(xs, ys)
        self._footprint = np.column_stack([gx.ravel(), gy.ravel()])
        self._footprint_x = np.ascontiguousarray(self._footprint[:, 0])
        self._footprint_y = np.ascontiguousarray(self._footprint[:, 1])
        self.world.update(0.0)
        if self._collides(self.state.x, self.state.y, self.state.yaw):
            raise ValueError(f"the robot cannot start at {self.start}: it overlaps an obstacle")
        self._sense()

    def place(self, world: SimWorld, pose: Pose2D) -> None:
        """Set the robot down at ``pose`` in ``world`` (another storey's, after a lift or a stair), at
        rest, its odometry starting there; its clock, distance and collisions go on."""
        self.world = world
        self._set_down(pose)
        self.world.update(self.time_s)
        if self._collides(self.state.x, self.state.y, self.state.yaw):
            raise BimnavError(f"the robot cannot stand at x={pose.x_m:.2f}, y={pose.y_m:.2f}: it overlaps an obstacle")
        self._sense()

    def _set_down(self, pose: Pose2D) -> None:
        self.state = _State(pose.x_m, pose.y_m, pose.yaw_rad)
        self._command = (0.0, 0.0)
        self._odom = [pose.x_m, pose.y_m, pose.yaw_rad]
        self._measured = (0.0, 0.0)
        self._scan: LaserScan | None = None
        self._next_scan_s = self.time_s
        self._next_uwb_s = self.time_s
        self._uwb: list[UwbRange] = []
        self._contact_at: tuple[float, float] | None = None

    # -- the Robot protocol ------------------------------------------------------------------------
    def send_velocity(self, v_mps: float, w_radps: float) -> None:
        r = self.robot
        self._command = (float(min(max(v_mps, -r.max_speed_mps), r.max_speed_mps)),
                         float(min(max(w_radps, -r.max_turn_radps), r.max_turn_radps)))

    def stop(self) -> None:
        self._command = (0.0, 0.0)

    def advance(self, dt_s: float) -> None:
        steps = max(1, int(round(dt_s / self.physics_dt_s)))
        for _ in range(steps):
            self._step(dt_s / steps)
        for watcher in self._watchers:
            watcher(self.true_pose())

    def watch(self, watcher: Callable[[Pose2D], None]) -> None:
        """Call ``watcher`` with the true pose now and after every :meth:`advance` (to score a run)."""
        self._watchers.append(watcher)
        watcher(self.true_pose())

    def odometry(self) -> Odometry:
        v, w = self._measured
        return Odometry(self.time_s, self._odom[0], self._odom[1], self._odom[2], v, w)

    def imu(self) -> ImuReading:
        s = self.sensors
        return ImuReading(self.time_s, self.state.w + s.imu_bias_radps + self.rng.normal(0.0, s.imu_noise_radps))

    def scan(self) -> LaserScan | None:
        """The newest lidar sweep (None before the first); readers tell new ones by their time."""
        return self._scan

    def obstacle_view(self) -> ObstacleView:
        s = self.sensors
        x, y = self.world.local(self.state.x, self.state.y)
        ranges = self._cast(x, y, self.state.yaw + self._depth_angles, s.depth_range_m, glass_visible=True)
        front = self.robot.length_m / 2
        return ObstacleView(self.time_s, self._depth_angles, np.maximum(ranges - front, 0.0))

    def uwb_ranges(self) -> list[UwbRange]:
        ranges, self._uwb = self._uwb, []
        return ranges

    # -- the truth, for scoring only ---------------------------------------------------------------
    def true_pose(self) -> Pose2D:
        return Pose2D(self.state.x, self.state.y, self.state.yaw)

    @property
    def speed_mps(self) -> float:
        return self.state.v

    # -- physics ------------------------------------------------------------------------------------
    def _step(self, dt: float) -> None:
        r, st = self.robot, self.state
        v_cmd, w_cmd = self._command
        # np.clip's arithmetic, in plain floats
        st.v += min(max(v_cmd - st.v, -r.max_accel_mps2 * dt), r.max_accel_mps2 * dt)
        st.w += min(max(w_cmd - st.w, -r.max_turn_accel_radps2 * dt), r.max_turn_accel_radps2 * dt)
        yaw = st.yaw + st.w * dt
        x = st.x + st.v * math.cos(st.yaw + st.w * dt / 2) * dt
        y = st.y + st.v * math.sin(st.yaw + st.w * dt / 2) * dt
        self.time_s += dt
        self.world.update(self.time_s, (st.x, st.y, self.robot.circumscribed_radius_m))
        if self._collides(x, y, yaw):
            # it stops at the wall: no pose inside an obstacle, ever. One contact is one collision,
            # however long the robot keeps pushing.
            if self._contact_at is None:
                self.collisions += 1
            self._contact_at = (st.x, st.y)
            st.v = st.w = 0.0
        elif self.bodies is not None and self.bodies.touching(self, x, y, yaw):
            st.v = st.w = 0.0  # it stops at another robot as at a wall; the fleet counts the contact
        else:
            if self._contact_at is not None and math.dist(self._contact_at, (x, y)) > 0.1:
                self._contact_at = None
            self.distance_m += math.hypot(x - st.x, y - st.y)
            st.x, st.y, st.yaw = x, y, math.atan2(math.sin(yaw), math.cos(yaw))
        self._integrate_odometry(dt)
        self._sense()

    def _collides(self, x: float, y: float, yaw: float) -> bool:
        lx, ly = self.world.local(0.0, 0.0)
        return _raycast.footprint_collides(self.world.cells, self._footprint_x, self._footprint_y, x, y,
                                           math.cos(yaw), math.sin(yaw), lx, ly, self.world.resolution_m)

    def _integrate_odometry(self, dt: float) -> None:
        s, st = self.sensors, self.state
        if st.v == 0.0 and st.w == 0.0:  # wheels that do not turn count no ticks
            self._measured = (0.0, 0.0)
            return
        v = st.v * self._odom_scale + self.rng.normal(0.0, s.odom_noise_mps)
        w = st.w * self._odom_scale + self.rng.normal(0.0, s.odom_turn_noise_radps)
        if self.rng.random() < s.odom_slip_p:  # a wheel slips: the wheels turn, the robot does not
            v *= 1.0 + self.rng.uniform(0.1, 0.4)
        self._measured = (v, w)
        ox, oy, oyaw = self._odom
        self._odom = [ox + v * math.cos(oyaw + w * dt / 2) * dt, oy + v * math.sin(oyaw + w * dt / 2) * dt,
                      math.atan2(math.sin(oyaw + w * dt), math.cos(oyaw + w * dt))]

    def _sense(self) -> None:
        s, st = self.sensors, self.state
        if self.time_s + 1e-9 >= self._next_scan_s:
            self._next_scan_s += 1.0 / s.lidar_rate_hz
            x, y = self.world.local(st.x, st.y)
            ranges = self._cast(x, y, st.yaw + self._lidar_angles, self.robot.lidar_range_m[1], glass_visible=False)
            ranges = ranges + self.rng.normal(0.0, s.lidar_noise_m, ranges.shape)
            ranges[(ranges < self.robot.lidar_range_m[0]) | (ranges > self.robot.lidar_range_m[1])] = np.inf
            self._scan = LaserScan(self.time_s, self._lidar_angles.copy(), ranges, *self.robot.lidar_range_m)
        if self.world.beacons and self.time_s + 1e-9 >= self._next_uwb_s:
            self._next_uwb_s += 1.0 / s.uwb_rate_hz
            self._uwb += self._uwb_sweep()

    def _cast(self, x: float, y: float, angles: np.ndarray, max_range: float, *, glass_visible: bool) -> np.ndarray:
        if self.bodies is not None:
            with self.bodies.painted(self, max_range):
                return self._cast_cells(x, y, angles, max_range, glass_visible=glass_visible)
        return self._cast_cells(x, y, angles, max_range, glass_visible=glass_visible)

    def _cast_cells(self, x: float, y: float, angles: np.ndarray, max_range: float, *,
                    glass_visible: bool) -> np.ndarray:
        s = self.sensors
        draws = self.rng.random((len(angles), 4))
        return self.world.cast(x, y, angles, max_range, draws, (
            1.0 if glass_visible else s.glass_normal_return_p, 0.0 if glass_visible else s.glass_oblique_pass_p,
            math.radians(s.glass_normal_incidence_deg), 0.0 if glass_visible else s.glass_spurious_spread,
            0.0 if glass_visible else s.glass_mirror_p), faces=s.lidar_faces)

    def _uwb_sweep(self) -> list[UwbRange]:
        """A reading of every beacon from where the robot stands (:mod:`bimnav.sim.radio`'s model)."""
        tag = (self.state.x, self.state.y, self.robot.uwb_tag_height_m)
        # which radio paths a wall or a box is on, all beacons at once (no draws: the draws stay in order)
        true_ranges, blocked = radio.radio_paths(self.world, tag, self._beacons_local())
        out = []
        for beacon, true_range, through in zip(self.world.beacons, true_ranges, blocked):
            measured = radio.uwb_reading(true_range, bool(through), self.sensors, self.rng)
            if measured is not None:
                out.append(UwbRange(self.time_s, beacon.id, measured, *tag))
        return out

    def _beacons_local(self) -> np.ndarray:
        """The world's beacons in its grid frame (N×3), made again only for another world."""
        if getattr(self, "_beacons_of", None) is not self.world:
            self._beacons_of = self.world
            self._beacons_at = np.array([(*self.world.local(b.position_m[0], b.position_m[1]), b.position_m[2])
                                         for b in self.world.beacons], dtype=np.float64).reshape(-1, 3)
        return self._beacons_at
