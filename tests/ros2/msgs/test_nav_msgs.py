"""nav_msgs on the wire: maps, paths and odometry, the bytes packed by hand from the CDR rules."""

from __future__ import annotations

import numpy as np
import pytest
from cdr_packing import Cdr

from bimnav.ros2 import msgs

IDENTITY = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_map_is_header_metadata_and_int8_cells(seed):
    cells = np.random.default_rng(seed).choice([-1, 0, 100], size=6).tolist()
    origin = msgs.Pose(msgs.Point(-1.5, 2.25, 0.0))
    msg = msgs.OccupancyGrid(msgs.Header(msgs.Time(4, 5), "map"),
                             msgs.MapMetaData(msgs.Time(4, 5), 0.05, 3, 2, origin), cells)
    expected = (Cdr().header(4, 5, "map").int32(4).uint32(5).float32(0.05).uint32(3).uint32(2)
                .float64(-1.5, 2.25, 0.0, 0.0, 0.0, 0.0, 1.0).uint32(6).int8(*cells))
    assert msg.serialize() == expected.bytes()
    back = msgs.OccupancyGrid.deserialize(msg.serialize())
    assert list(back.data) == cells and back.info.width == 3


def test_a_path_is_a_counted_sequence_of_stamped_poses():
    header = msgs.Header(msgs.Time(9, 0), "map")
    poses = [msgs.PoseStamped(header, msgs.Pose(msgs.Point(float(i), -float(i), 0.0))) for i in range(2)]
    expected = Cdr().header(9, 0, "map").uint32(2)
    for i in range(2):
        expected.header(9, 0, "map").float64(float(i), -float(i), 0.0, 0.0, 0.0, 0.0, 1.0)
    assert msgs.Path(header, poses).serialize() == expected.bytes()
    assert msgs.Path(header, []).serialize() == Cdr().header(9, 0, "map").uint32(0).bytes()


def test_odometry_holds_pose_and_twist_with_their_covariances():
    covariance = [float(i) for i in range(36)]
    msg = msgs.Odometry(msgs.Header(msgs.Time(1, 500), "odom"), "base_link",
                        msgs.PoseWithCovariance(msgs.Pose(), covariance),
                        msgs.TwistWithCovariance(msgs.Twist(msgs.Vector3(x=0.5), msgs.Vector3(z=0.1)), covariance[::-1]))
    expected = (Cdr().header(1, 500, "odom").string("base_link").float64(*IDENTITY, *covariance)
                .float64(0.5, 0.0, 0.0, 0.0, 0.0, 0.1, *covariance[::-1]))
    assert msg.serialize() == expected.bytes()
