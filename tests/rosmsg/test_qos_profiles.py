"""QoS profiles: the values of rmw's qos_profiles.h and tf2_ros/qos.hpp, DDS's request/offer rule, and
``offered_qos_profiles`` read back as YAML against rmw's enums (ros2/rmw ``rmw/types.h``) and
RMW_DURATION_INFINITE (INT64_MAX nanoseconds)."""

from __future__ import annotations

import itertools

import pytest
import yaml

from bimnav.rosmsg import qos_profiles as qos
from bimnav.rosmsg.qos_profiles import Durability, QosProfile, Reliability, offered_qos_yaml

# rmw/types.h: rmw_qos_history_policy_e, rmw_qos_reliability_policy_e, rmw_qos_durability_policy_e,
# rmw_qos_liveliness_policy_e
RMW_HISTORY_KEEP_LAST, RMW_HISTORY_KEEP_ALL = 1, 2
RMW_RELIABILITY = {Reliability.RELIABLE: 1, Reliability.BEST_EFFORT: 2}
RMW_DURABILITY = {Durability.TRANSIENT_LOCAL: 1, Durability.VOLATILE: 2}
RMW_LIVELINESS_AUTOMATIC = 1
INT64_MAX = 2**63 - 1


@pytest.mark.parametrize(("profile", "reliability", "durability", "depth"), [
    (qos.SENSOR_DATA, Reliability.BEST_EFFORT, Durability.VOLATILE, 5),  # rmw_qos_profile_sensor_data
    (qos.DEFAULT, Reliability.RELIABLE, Durability.VOLATILE, 10),  # rmw_qos_profile_default
    (qos.LATCHED, Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 1),  # tf2_ros::StaticBroadcasterQoS
    (qos.TF, Reliability.RELIABLE, Durability.VOLATILE, 100),  # tf2_ros::DynamicBroadcasterQoS
    (qos.TF_STATIC_LISTENER, Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 100),  # tf2_ros::StaticListenerQoS
    (qos.DISCOVERY_INFO_READER, Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, None),  # rmw_cyclonedds
])
def test_profiles_hold_the_values_of_rmw_and_tf2(profile, reliability, durability, depth):
    assert (profile.reliability, profile.durability, profile.depth) == (reliability, durability, depth)


def test_a_bad_depth_is_refused():
    with pytest.raises(ValueError, match="at least 1"):
        QosProfile(Reliability.RELIABLE, Durability.VOLATILE, 0)


@pytest.mark.parametrize(("reader", "writer"), list(itertools.product(
    itertools.product(Reliability, Durability), repeat=2)))
def test_a_reader_matches_a_writer_that_offers_at_least_what_it_asks(reader, writer):
    ask, offer = QosProfile(*reader, 10), QosProfile(*writer, 1)
    order = {Reliability.BEST_EFFORT: 0, Reliability.RELIABLE: 1, Durability.VOLATILE: 0, Durability.TRANSIENT_LOCAL: 1}
    expected = order[writer[0]] >= order[reader[0]] and order[writer[1]] >= order[reader[1]]
    assert ask.compatible_with_writer(offer) is expected


def test_offered_qos_reads_back_as_rmw_profiles_with_infinite_durations():
    profiles = [qos.SENSOR_DATA, qos.LATCHED, qos.DISCOVERY_INFO_READER]
    read = yaml.safe_load(offered_qos_yaml(profiles))
    infinite = dict(zip(("sec", "nsec"), divmod(INT64_MAX, 10**9)))
    assert len(read) == 3
    for entry, profile in zip(read, profiles):
        keep_all = profile.depth is None
        assert entry["history"] == (RMW_HISTORY_KEEP_ALL if keep_all else RMW_HISTORY_KEEP_LAST)
        assert entry["depth"] == (0 if keep_all else profile.depth)
        assert entry["reliability"] == RMW_RELIABILITY[profile.reliability]
        assert entry["durability"] == RMW_DURABILITY[profile.durability]
        assert entry["liveliness"] == RMW_LIVELINESS_AUTOMATIC
        assert entry["deadline"] == entry["lifespan"] == entry["liveliness_lease_duration"] == infinite
        assert entry["avoid_ros_namespace_conventions"] is False
    assert offered_qos_yaml([]) == ""
