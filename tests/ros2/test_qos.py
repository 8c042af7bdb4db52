"""QoS profiles made into Cyclone QoS as rmw_cyclonedds's create_readwrite_qos makes them (the profiles'
values: tests/rosmsg/test_qos_profiles.py)."""

from __future__ import annotations

from cyclonedds.qos import Policy
from cyclonedds.util import duration

from bimnav.ros2 import qos


def test_a_latched_profile_becomes_the_qos_rmw_cyclonedds_makes():
    made = qos.dds_qos(qos.LATCHED, user_data=b"typehash=RIHS01_x;")
    assert made[Policy.Reliability] == Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True))
    assert made[Policy.History] == Policy.History.KeepLast(1)
    assert made[Policy.Durability] == Policy.Durability.TransientLocal
    assert made[Policy.DurabilityService].history == Policy.History.KeepLast(1)
    assert made[Policy.WriterDataLifecycle] == Policy.WriterDataLifecycle(autodispose=False)
    assert made[Policy.DataRepresentation] == Policy.DataRepresentation(use_cdrv0_representation=True)
    assert made[Policy.Userdata].data == b"typehash=RIHS01_x;"


def test_sensor_data_is_best_effort_volatile():
    made = qos.dds_qos(qos.SENSOR_DATA)
    assert made[Policy.Reliability] == Policy.Reliability.BestEffort
    assert made[Policy.Durability] == Policy.Durability.Volatile
    assert made[Policy.History] == Policy.History.KeepLast(5)


def test_keep_all():
    assert qos.dds_qos(qos.DISCOVERY_INFO_READER)[Policy.History] == Policy.History.KeepAll
