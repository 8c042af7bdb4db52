"""geometry_msgs on the wire: the bytes packed by hand from the CDR rules (cdr_packing), read back."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cdr_packing import Cdr

from bimnav.ros2 import msgs

SEEDS = [0, 1, 2]


@pytest.mark.parametrize("seed", SEEDS)
def test_a_twist_is_the_header_and_six_doubles(seed):
    lin, ang = np.random.default_rng(seed).normal(size=(2, 3)).tolist()
    msg = msgs.Twist(msgs.Vector3(*lin), msgs.Vector3(*ang))
    assert msg.serialize() == Cdr().float64(*lin, *ang).bytes()
    assert msgs.Twist.deserialize(msg.serialize()) == msg


@pytest.mark.parametrize("frame_id", ["", "m", "odom_x", "base_link"])
def test_a_stamped_pose_pads_its_frame_id_to_the_next_double(frame_id):
    msg = msgs.PoseStamped(msgs.Header(msgs.Time(-3, 999_999_999), frame_id),
                           msgs.Pose(msgs.Point(1.5, -2.25, 0.1), msgs.Quaternion(0.0, 0.0, 0.38268343, 0.9238795)))
    expected = Cdr().header(-3, 999_999_999, frame_id).float64(1.5, -2.25, 0.1, 0.0, 0.0, 0.38268343, 0.9238795)
    assert msg.serialize() == expected.bytes()
    assert len(expected.body) == 8 + math.ceil((4 + len(frame_id) + 1) / 8) * 8 + 7 * 8


def test_covariances_are_36_doubles_without_a_length():
    covariance = [float(i) - 17.5 for i in range(36)]
    msg = msgs.PoseWithCovarianceStamped(msgs.Header(msgs.Time(12, 5), "map"),
                                         msgs.PoseWithCovariance(msgs.Pose(), covariance))
    expected = Cdr().header(12, 5, "map").float64(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, *covariance)
    assert msg.serialize() == expected.bytes()
    twist = msgs.TwistWithCovariance(msgs.Twist(), covariance[::-1])
    assert twist.serialize() == Cdr().float64(*[0.0] * 6, *covariance[::-1]).bytes()


def test_a_transform_names_its_child_between_header_and_transform():
    msg = msgs.TransformStamped(msgs.Header(msgs.Time(1, 2), "map"), "odom",
                                msgs.Transform(msgs.Vector3(3.0, -4.0, 0.0), msgs.Quaternion(0.0, 0.0, -0.5, 0.8660254)))
    expected = Cdr().header(1, 2, "map").string("odom").float64(3.0, -4.0, 0.0, 0.0, 0.0, -0.5, 0.8660254)
    assert msg.serialize() == expected.bytes()
    stamped = msgs.TwistStamped(msgs.Header(msgs.Time(0, 7), "base_link"), msgs.Twist(msgs.Vector3(x=0.3)))
    assert stamped.serialize() == Cdr().header(0, 7, "base_link").float64(0.3, *[0.0] * 5).bytes()


def test_the_defaults_are_those_of_the_msg_files():
    assert msgs.Quaternion() == msgs.Quaternion(0.0, 0.0, 0.0, 1.0)  # Quaternion.msg: w 1
    assert msgs.Pose().orientation.w == 1.0 and list(msgs.PoseWithCovariance().covariance) == [0.0] * 36
