"""A FAKE Nav2, the other process of tests/ros2/test_nav2.py — a test peer, not Nav2 and no part of bimnav.

``python test_nav2_fake_peer.py DOMAIN_ID X Y YAW PROBES_JSON`` stands in for a robot running Nav2, on the
topics of bimnav's Nav2 mode and only those (docs/ros2.md, "Nav2 mode"):

- like bt_navigator, it takes each ``geometry_msgs/PoseStamped`` on ``goal_pose`` as the goal it drives to,
  preempting the one before; it drives straight at 2 m/s, ignoring walls (it is a kinematic point);
- like AMCL and a robot's odometry, it publishes ``map`` → ``odom`` (a fixed, non-trivial offset) and
  ``odom`` → ``base_link`` on ``/tf`` at 50 Hz, ``nav_msgs/Odometry`` on ``odom``, and ``amcl_pose`` (latched)
  at 2 Hz;
- like a keepout filter, it reads ``costmap_filter_info`` and ``keepout_filter_mask``, and like a speed
  filter ``speed_costmap_filter_info`` and ``speed_filter_mask`` (all latched).

It prints a JSON line per goal (``goal``), mask (``mask``: its size, the number of cells at 100, and the
value at each probe point, located with the mask's own origin and resolution; ``speed_mask`` likewise) and
filter info (``info``, ``speed_info``), and of bimnav's path (``path``: its first and last point, its length),
then ``ready``; when stdin closes it prints its last pose (``pose``) and exits.
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time

import numpy as np
import pytest

from bimnav.geometry import Pose2D
from bimnav.ros2 import convert, msgs, qos
from bimnav.ros2.node import Node

pytestmark = pytest.mark.serial  # real time over DDS

SPEED_MPS = 2.0
RATE_HZ = 50.0
MAP_TO_ODOM = Pose2D(1.5, -2.0, 0.4)  # where AMCL would put the odometry frame: not the identity


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    c, s = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    return Pose2D(a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m, a.yaw_rad + b.yaw_rad)


def inverse(a: Pose2D) -> Pose2D:
    c, s = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    return Pose2D(-c * a.x_m - s * a.y_m, s * a.x_m - c * a.y_m, -a.yaw_rad)


_STDOUT = threading.Lock()


def emit(document: dict) -> None:
    """One JSON line, whole: the subscriptions' callbacks run on several DDS threads, and ``print`` writes a
    line's text and its end apart, so two at once could fuse into one line that is no JSON."""
    with _STDOUT:
        sys.stdout.write(json.dumps(document) + "\n")
        sys.stdout.flush()


def main(domain: int, pose: Pose2D, probes: list[tuple[float, float]]) -> None:
    lock = threading.Lock()
    goal: list[Pose2D | None] = [None]

    def on_goal(msg: msgs.PoseStamped) -> None:
        target = convert.pose2d(msg.pose)
        with lock:
            goal[0] = target
        emit({"goal": [target.x_m, target.y_m, target.yaw_rad], "frame_id": msg.header.frame_id})

    def on_mask(msg: msgs.OccupancyGrid, key: str = "mask") -> None:
        info = msg.info
        values = []
        for x, y in probes:
            col = math.floor((x - info.origin.position.x) / info.resolution)
            row = math.floor((y - info.origin.position.y) / info.resolution)
            inside = 0 <= col < info.width and 0 <= row < info.height
            values.append(msg.data[row * info.width + col] if inside else None)
        emit({key: {"width": info.width, "height": info.height, "frame_id": msg.header.frame_id,
                       "keepout_cells": sum(1 for v in msg.data if v == 100), "probes": values}})

    def on_info(msg: msgs.CostmapFilterInfo, key: str = "info") -> None:
        emit({key: {"type": msg.type, "filter_mask_topic": msg.filter_mask_topic, "base": msg.base,
                       "multiplier": msg.multiplier}})

    with Node("fake_nav2", domain_id=domain) as node:
        subscriptions = [
            node.subscription("goal_pose", msgs.PoseStamped, qos.DEFAULT, callback=on_goal),
            node.subscription("keepout_filter_mask", msgs.OccupancyGrid, qos.LATCHED, callback=on_mask),
            node.subscription("costmap_filter_info", msgs.CostmapFilterInfo, qos.LATCHED, callback=on_info),
            node.subscription("bimnav/path", msgs.Path, qos.DEFAULT,
                              callback=lambda msg: emit({"path": [[p.pose.position.x, p.pose.position.y]
                                                                  for p in (msg.poses[0], msg.poses[-1])] + [len(msg.poses)]})),
            node.subscription("speed_filter_mask", msgs.OccupancyGrid, qos.LATCHED,
                              callback=lambda msg: on_mask(msg, "speed_mask")),
            node.subscription("speed_costmap_filter_info", msgs.CostmapFilterInfo, qos.LATCHED,
                              callback=lambda msg: on_info(msg, "speed_info")),
        ]
        tf = node.publisher("/tf", msgs.TFMessage, qos.TF)
        odom = node.publisher("odom", msgs.Odometry, qos.DEFAULT)
        amcl = node.publisher("amcl_pose", msgs.PoseWithCovarianceStamped, qos.LATCHED)
        done = threading.Event()
        threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
        emit({"ready": True})
        dt, tick, v = 1.0 / RATE_HZ, 0, 0.0
        deadline = time.monotonic() + 120.0
        while not done.is_set() and time.monotonic() < deadline:
            with lock:
                target = goal[0]
            v = 0.0
            if target is not None:
                dx, dy = target.x_m - pose.x_m, target.y_m - pose.y_m
                distance = math.hypot(dx, dy)
                if distance > 1e-6:
                    step = min(SPEED_MPS * dt, distance)
                    pose = Pose2D(pose.x_m + dx / distance * step, pose.y_m + dy / distance * step, math.atan2(dy, dx))
                    v = step / dt
                else:
                    pose = target
            now = time.time()
            odom_pose = compose(inverse(MAP_TO_ODOM), pose)
            tf.publish(msgs.TFMessage(transforms=[
                convert.transform_stamped_msg(MAP_TO_ODOM, parent_frame="map", child_frame="odom", time_s=now),
                convert.transform_stamped_msg(odom_pose, parent_frame="odom", child_frame="base_link", time_s=now)]))
            odom.publish(msgs.Odometry(header=convert.header(now, "odom"), child_frame_id="base_link",
                                       pose=msgs.PoseWithCovariance(pose=convert.pose_msg(odom_pose)),
                                       twist=msgs.TwistWithCovariance(twist=convert.twist_msg(v, 0.0))))
            if tick % int(RATE_HZ / 2) == 0:
                amcl.publish(convert.pose_with_covariance_stamped_msg(pose, 0.01 * np.eye(3), time_s=now))
            tick += 1
            time.sleep(dt)
        emit({"pose": [pose.x_m, pose.y_m, pose.yaw_rad]})
        for subscription in subscriptions:
            subscription.close()


if __name__ == "__main__":
    main(int(sys.argv[1]), Pose2D(float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])),
         [tuple(p) for p in json.loads(sys.argv[5])])
