"""The digital twin as a ROS 2 robot on the wire, as Gazebo is behind its ROS bridge.

A :class:`TwinBridge` runs a :class:`bimnav.sim.Simulator` in real time (its clock follows the wall
clock) and speaks for it as a robot's own drivers would, in the node's namespace ``NS``
(:data:`bimnav.rosmsg.topics.TWIN_TOPICS`):

========================  ==========================================  ==============
topic                     type                                        QoS
========================  ==========================================  ==============
``NS/odom``               nav_msgs/Odometry, 50 Hz, ``odom`` →        ``DEFAULT``
                          ``base_link``
``NS/scan``               sensor_msgs/LaserScan, 10 Hz, ``base_link`` ``SENSOR_DATA``
``NS/imu/data``           sensor_msgs/Imu (the gyro), 50 Hz           ``SENSOR_DATA``
``NS/uwb/ranges``         sensor_msgs/Range, one per beacon heard     ``SENSOR_DATA``
``/tf``                   ``odom`` → ``base_link``, 50 Hz             ``TF``
``/clock``                rosgraph_msgs/Clock, 50 Hz                  ``DEFAULT``
``NS/cmd_vel`` (read)     geometry_msgs/Twist or TwistStamped         ``DEFAULT``
========================  ==========================================  ==============

Odometry starts at the identity where the robot starts (REP 105: ``odom`` is where the wheels began),
stamps are the wall clock's time at the start plus the simulated time since, and ``/clock`` says the
same, so nodes run with or without ``use_sim_time``. A base stops by itself when no command comes for
``command_timeout_s`` (a base controller's own watchdog, 0.5 s like ``cmd_vel_timeout`` of ROS 2's
diff_drive_controller). The truth stays in the process: :meth:`TwinBridge.summary` (collisions,
distance, the true pose) is what ``bimnav twin`` prints when it ends.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, replace

from bimnav.geometry import Pose2D
from bimnav.geometry.messages import Odometry
from bimnav.ros2 import convert, msgs
from bimnav.ros2.node import Node
from bimnav.rosmsg.frames import BASE_LINK_FRAME, ODOM_FRAME
from bimnav.rosmsg.topics import CLOCK_TOPIC, TF_TOPIC, TWIN_CMD_VEL, TWIN_IMU, TWIN_ODOM, TWIN_SCAN, TWIN_UWB
from bimnav.sim import Simulator

ORIGIN = Pose2D(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TwinRates:
    """How the twin speaks: its odometry (and tf, clock, IMU) rate and its base's command timeout.
    The lidar's and the UWB radio's rates are the simulator's (:class:`bimnav.sim.SensorSpec`)."""

    odom_rate_hz: float = 50.0
    command_timeout_s: float = 0.5


class TwinBridge:
    """``simulator`` on ``node``'s topics; :meth:`run` steps it in real time until :meth:`shutdown`."""

    def __init__(self, simulator: Simulator, node: Node, *, cmd_vel_stamped: bool = False,
                 rates: TwinRates = TwinRates(), clock_offset_s: float | None = None) -> None:
        self.simulator, self.node, self.rates = simulator, node, rates
        self.clock_offset_s = time.time() if clock_offset_s is None else clock_offset_s
        self._start = simulator.odometry()
        self._odom = node.publisher(TWIN_ODOM.name, msgs.Odometry, TWIN_ODOM.qos)
        self._scan = node.publisher(TWIN_SCAN.name, msgs.LaserScan, TWIN_SCAN.qos)
        self._imu = node.publisher(TWIN_IMU.name, msgs.Imu, TWIN_IMU.qos)
        self._range_type = node.distro.range_type
        self._uwb = node.publisher(TWIN_UWB.name, self._range_type, TWIN_UWB.qos)
        self._tf = node.publisher(TF_TOPIC.name, msgs.TFMessage, TF_TOPIC.qos)
        self._clock = node.publisher(CLOCK_TOPIC.name, msgs.Clock, CLOCK_TOPIC.qos)
        self._lock = threading.Lock()
        self._command = (0.0, 0.0)
        self._commanded_at = -float("inf")  # monotonic seconds of the last command
        self.commands = 0
        self._stopping = threading.Event()
        self._last_scan_s: float | None = None
        cmd_type: type[msgs.Twist] | type[msgs.TwistStamped] = msgs.TwistStamped if cmd_vel_stamped else msgs.Twist
        node.subscription(TWIN_CMD_VEL.name, cmd_type, TWIN_CMD_VEL.qos, callback=self._on_command)

    # -- the loop -----------------------------------------------------------------------------------
    def run(self) -> None:
        """Step and publish every odometry period, the simulated time kept on the wall clock's (a slow
        period is caught up by a longer step, never by running faster), until :meth:`shutdown`. Run
        again, it goes on from where it was (as a robot whose cable was out a while)."""
        self._stopping.clear()
        period = 1.0 / self.rates.odom_rate_hz
        began, stepped = time.monotonic(), 0.0
        self.publish()
        while not self._stopping.wait(max(0.0, began + stepped + period - time.monotonic())):
            behind = time.monotonic() - began - stepped
            self.step(max(period, behind))
            stepped += max(period, behind)

    def shutdown(self) -> None:
        self._stopping.set()

    def step(self, dt_s: float) -> None:
        """One period: obey the newest command (or stop, it being too old), advance, publish."""
        with self._lock:
            fresh = time.monotonic() - self._commanded_at <= self.rates.command_timeout_s
            v, w = self._command
        if fresh:
            self.simulator.send_velocity(v, w)
        else:
            self.simulator.stop()
        self.simulator.advance(dt_s)
        self.publish()

    def publish(self) -> None:
        """The robot's state now: odometry, tf, clock and IMU; the lidar sweep and UWB ranges new since
        the last call."""
        sim = self.simulator
        now = self.clock_offset_s + sim.time_s
        odometry = self.odometry()
        self._odom.publish(convert.odometry_msg(odometry))
        pose = Pose2D(odometry.x_m, odometry.y_m, odometry.yaw_rad)
        self._tf.publish(msgs.TFMessage(transforms=[convert.transform_stamped_msg(
            pose, parent_frame=ODOM_FRAME, child_frame=BASE_LINK_FRAME, time_s=now)]))
        self._clock.publish(convert.clock_msg(now))
        reading = sim.imu()
        self._imu.publish(convert.imu_msg(replace(reading, time_s=now),
                                          yaw_rate_variance=sim.sensors.imu_noise_radps ** 2))
        scan = sim.scan()
        if scan is not None and scan.time_s != self._last_scan_s:
            self._last_scan_s = scan.time_s
            stamped = replace(scan, time_s=self.clock_offset_s + scan.time_s)
            self._scan.publish(convert.laser_scan_msg(stamped, scan_time_s=1.0 / sim.sensors.lidar_rate_hz))
        for uwb in sim.uwb_ranges():
            self._uwb.publish(convert.range_msg(replace(uwb, time_s=self.clock_offset_s + uwb.time_s),
                                                msg_type=self._range_type,
                                                variance_m2=sim.sensors.uwb_noise_m ** 2))

    def odometry(self) -> Odometry:
        """The wheels' odometry in the ``odom`` frame (the identity where the robot started), stamped."""
        wheels = self.simulator.odometry()
        start = Pose2D(self._start.x_m, self._start.y_m, self._start.yaw_rad)
        pose = ORIGIN.carried(start, Pose2D(wheels.x_m, wheels.y_m, wheels.yaw_rad))
        return Odometry(self.clock_offset_s + wheels.time_s, pose.x_m, pose.y_m, pose.yaw_rad,
                        wheels.v_mps, wheels.w_radps)

    def summary(self) -> dict:
        """What only the twin knows: collisions, distance driven, the true pose, the commands obeyed."""
        sim, truth = self.simulator, self.simulator.true_pose()
        return {"sim_time_s": round(sim.time_s, 3), "collisions": sim.collisions, "distance_m": round(sim.distance_m, 3),
                "true_pose": {"x": round(truth.x_m, 3), "y": round(truth.y_m, 3), "yaw": round(truth.yaw_rad, 4)},
                "commands": self.commands}

    def _on_command(self, msg: msgs.Twist | msgs.TwistStamped) -> None:
        with self._lock:
            self._command = convert.velocity(msg)
            self._commanded_at = time.monotonic()
            self.commands += 1
