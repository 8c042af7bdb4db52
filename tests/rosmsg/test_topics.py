"""The topic table follows ROS 2's conventions (shared/ROS2.md): sensor streams best effort, keep last 5;
commands, odometry and poses reliable, keep last 10; maps (and the building's markers, drawn once) latched;
/tf with tf2's profile; REP 105's frames."""

from __future__ import annotations

import pytest

from bimnav.rosmsg import catalog, frames, qos_profiles, topics

ALL = {name: value for name, value in vars(topics).items() if isinstance(value, topics.Topic)}
EXPECTED_QOS = {
    catalog.LASER_SCAN.name: qos_profiles.SENSOR_DATA, catalog.IMU.name: qos_profiles.SENSOR_DATA,
    catalog.RANGE.name: qos_profiles.SENSOR_DATA, catalog.OCCUPANCY_GRID.name: qos_profiles.LATCHED,
    catalog.TF_MESSAGE.name: qos_profiles.TF, catalog.ODOMETRY.name: qos_profiles.DEFAULT,
    catalog.TWIST.name: qos_profiles.DEFAULT, catalog.POSE_STAMPED.name: qos_profiles.DEFAULT,
    catalog.POSE_WITH_COVARIANCE_STAMPED.name: qos_profiles.DEFAULT, catalog.PATH.name: qos_profiles.DEFAULT,
    catalog.CLOCK.name: qos_profiles.DEFAULT, catalog.MARKER_ARRAY.name: qos_profiles.LATCHED,
}


@pytest.mark.parametrize("name", sorted(ALL))
def test_each_topic_has_the_qos_ros2_gives_its_type(name):
    topic = ALL[name]
    assert topic.qos == EXPECTED_QOS[topic.type.name]


def test_each_group_lists_its_topics_once_and_every_topic_is_in_a_group():
    groups = (topics.MISSION_LOG_TOPICS, topics.TWIN_TOPICS, topics.OPERATOR_TOPICS)
    for group in groups:
        assert len({t.name for t in group}) == len(group)
    assert {t for group in groups for t in group} == set(ALL.values())


def test_the_mission_log_names_are_absolute_and_the_robots_own_relative():
    assert all(t.name.startswith("/") for t in topics.MISSION_LOG_TOPICS)
    assert [t.name for t in topics.TWIN_TOPICS if t.name.startswith("/")] == ["/tf", "/clock"]


def test_frames_are_those_of_rep_105():
    assert (frames.MAP_FRAME, frames.ODOM_FRAME, frames.BASE_LINK_FRAME) == ("map", "odom", "base_link")
