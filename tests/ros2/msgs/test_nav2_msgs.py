"""nav2_msgs/msg/CostmapFilterInfo: bimnav's CDR bytes against rosbags' serializer, with the type registered
from navigation2's own .msg text (nav2_msgs is not in rosbags' stores)."""

from __future__ import annotations

import dataclasses

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bimnav.ros2 import msgs

# ros-navigation/navigation2, nav2_msgs/msg/CostmapFilterInfo.msg as of a3a97043 (unchanged since #2149, 2021:
# the same in Humble, Jazzy and Kilted)
COSTMAP_FILTER_INFO_MSG = """\
std_msgs/Header header
# Type of plugin used (keepout filter, speed limit in m/s, speed limit in percent, etc...)
# 0: keepout/lanes filter
# 1: speed limit filter in % of maximum speed
# 2: speed limit filter in absolute values (m/s)
uint8 type
# Name of filter mask topic
string filter_mask_topic
# Multiplier base offset and multiplier coefficient for conversion of OccGrid.
# Used to convert OccupancyGrid data values to filter space values.
# data -> into some other number space:
# space = data * multiplier + base
float32 base
float32 multiplier
"""
# ros2/rcl_interfaces builtin_interfaces/msg/Time.msg and ros2/common_interfaces std_msgs/msg/Header.msg (fields)
TIME_MSG = "int32 sec\nuint32 nanosec\n"
HEADER_MSG = "builtin_interfaces/Time stamp\nstring frame_id\n"
TYPENAME = "nav2_msgs/msg/CostmapFilterInfo"


@pytest.fixture(scope="module")
def store():
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(TIME_MSG, "builtin_interfaces/msg/Time"))
    store.register(get_types_from_msg(HEADER_MSG, "std_msgs/msg/Header"))
    store.register(get_types_from_msg(COSTMAP_FILTER_INFO_MSG, TYPENAME))
    return store


SAMPLES = [
    {"sec": 1_700_000_000, "nanosec": 123_456_789, "frame_id": "map", "type": 0,
     "filter_mask_topic": "/keepout_filter_mask", "base": 0.0, "multiplier": 1.0},
    {"sec": 0, "nanosec": 0, "frame_id": "", "type": 2, "filter_mask_topic": "/jackal/speed_filter_mask",
     "base": 100.0, "multiplier": -1.0},
    {"sec": -5, "nanosec": 7, "frame_id": "odom", "type": 1, "filter_mask_topic": "", "base": 0.5,
     "multiplier": 0.25},
]


def _both(store, sample):
    types = store.types
    theirs = types[TYPENAME](
        header=types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=sample["sec"],
                                                                                     nanosec=sample["nanosec"]),
                                            frame_id=sample["frame_id"]),
        type=sample["type"], filter_mask_topic=sample["filter_mask_topic"], base=sample["base"],
        multiplier=sample["multiplier"])
    ours = msgs.CostmapFilterInfo(header=msgs.Header(stamp=msgs.Time(sec=sample["sec"], nanosec=sample["nanosec"]),
                                                     frame_id=sample["frame_id"]),
                                  type=sample["type"], filter_mask_topic=sample["filter_mask_topic"],
                                  base=sample["base"], multiplier=sample["multiplier"])
    return theirs, ours


@pytest.mark.parametrize("sample", SAMPLES)
def test_costmap_filter_info_bytes_equal_rosbags_bytes(store, sample):
    theirs, ours = _both(store, sample)
    assert ours.serialize() == bytes(store.serialize_cdr(theirs, TYPENAME))


@pytest.mark.parametrize("sample", SAMPLES)
def test_rosbags_reads_what_bimnav_wrote(store, sample):
    _, ours = _both(store, sample)
    back = store.deserialize_cdr(ours.serialize(), TYPENAME)
    assert (back.header.stamp.sec, back.header.stamp.nanosec, back.header.frame_id) == (
        sample["sec"], sample["nanosec"], sample["frame_id"])
    assert (back.type, back.filter_mask_topic, back.base, back.multiplier) == (
        sample["type"], sample["filter_mask_topic"], sample["base"], sample["multiplier"])


def test_fields_and_type_name_are_those_of_navigation2(store):
    _, fields = store.fielddefs[TYPENAME]
    assert [f.name for f in dataclasses.fields(msgs.CostmapFilterInfo)] == [name for name, _ in fields]
    assert msgs.CostmapFilterInfo.__idl_typename__ == "nav2_msgs::msg::dds_::CostmapFilterInfo_"
    assert msgs.ros_type_name(msgs.CostmapFilterInfo) == TYPENAME


def test_type_hash_equals_rosbags_of_the_registered_text(store):
    # what an Iron-on endpoint advertises in its USER_DATA (REP 2011); rosbags hashes the registered .msg
    assert msgs.type_hash(msgs.CostmapFilterInfo) == store.hash_rihs01(TYPENAME)
