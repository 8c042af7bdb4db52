"""sensor_msgs on the wire: scans, IMU readings and ranges (Humble's without ``variance``), the bytes
packed by hand from the CDR rules."""

from __future__ import annotations

import math

import pytest
from cdr_packing import Cdr

from bimnav.ros2 import msgs


@pytest.mark.parametrize("ranges", [[], [1.5], [1.5, math.inf, 0.1]])
def test_a_scan_is_seven_floats_and_two_counted_float_sequences(ranges):
    msg = msgs.LaserScan(msgs.Header(msgs.Time(2, 3), "base_link"), -1.0, 1.0, 0.5, 0.0, 0.1, 0.05, 12.0, ranges, [])
    expected = (Cdr().header(2, 3, "base_link").float32(-1.0, 1.0, 0.5, 0.0, 0.1, 0.05, 12.0)
                .uint32(len(ranges)).float32(*ranges).uint32(0))
    assert msg.serialize() == expected.bytes()
    back = msgs.LaserScan.deserialize(msg.serialize())
    assert list(back.ranges) == pytest.approx(ranges) and back.range_max == 12.0


def test_an_imu_reading_has_three_fixed_covariances():
    covariances = [[float(9 * k + i) for i in range(9)] for k in range(3)]
    msg = msgs.Imu(msgs.Header(msgs.Time(0, 1), "imu"), msgs.Quaternion(), covariances[0], msgs.Vector3(z=0.3),
                   covariances[1], msgs.Vector3(x=9.81), covariances[2])
    expected = (Cdr().header(0, 1, "imu").float64(0.0, 0.0, 0.0, 1.0, *covariances[0]).float64(0.0, 0.0, 0.3)
                .float64(*covariances[1]).float64(9.81, 0.0, 0.0, *covariances[2]))
    assert msg.serialize() == expected.bytes()


def test_a_range_ends_in_variance_from_iron_on_and_without_it_in_humble():
    header = msgs.Header(msgs.Time(5, 6), "beacon_7")
    common = Cdr().header(5, 6, "beacon_7").uint8(255).float32(6.25, 0.0, 100.0, 3.5)
    assert msgs.RangeHumble(header, 255, 6.25, 0.0, 100.0, 3.5).serialize() == common.bytes()
    assert msgs.Range(header, 255, 6.25, 0.0, 100.0, 3.5, 0.01).serialize() == common.float32(0.01).bytes()
    assert (msgs.Range.ULTRASOUND, msgs.Range.INFRARED) == (0, 1) == (msgs.RangeHumble.ULTRASOUND,
                                                                       msgs.RangeHumble.INFRARED)
