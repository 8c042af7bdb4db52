"""A message class's description is its catalog entry (bimnav.rosmsg.catalog, checked there against ROS 2's
.msg files), field for field; its ``.msg`` text parses, with rosbags (an independent parser with its own
copies of each distribution's files), to the distribution's definitions, and rebuilds the type's hash."""

from __future__ import annotations

import re

import pytest
from cyclonedds.idl import IdlStruct
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bimnav.ros2 import msgs
from bimnav.ros2.msgs import ros_type_name, type_hash
from bimnav.ros2.msgs.describe import message_definition, message_type
from bimnav.rosmsg import catalog
from bimnav.rosmsg.definitions import MessageType

JAZZY = get_typestore(Stores.ROS2_JAZZY)
HUMBLE = get_typestore(Stores.ROS2_HUMBLE)
ALL_TYPES = [t for t in (getattr(msgs, name) for name in [*msgs.__all__, "CostmapFilterInfo"])
             if isinstance(t, type) and issubclass(t, IdlStruct)]


def catalog_entry(cls: type) -> MessageType:
    """``PoseWithCovarianceStamped`` -> ``catalog.POSE_WITH_COVARIANCE_STAMPED`` (``TFMessage``: ``TF_MESSAGE``)."""
    return getattr(catalog, re.sub(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", cls.__name__).upper())


@pytest.mark.parametrize("cls", ALL_TYPES, ids=lambda t: t.__name__)
def test_each_class_is_described_as_its_catalog_entry(cls):
    assert message_type(cls) == catalog_entry(cls)
    assert message_type(cls).name == ros_type_name(cls)


def test_char_fields_and_constants_come_from_the_msg_files():
    assert [(f.type, f.shape) for f in message_type(msgs.GidHumble).fields] == [("char", "[24]")]
    assert message_type(msgs.Range).constants == ("uint8 ULTRASOUND=0", "uint8 INFRARED=1")
    assert message_type(msgs.Twist).constants == ()


@pytest.mark.parametrize("cls", ALL_TYPES, ids=lambda t: t.__name__)
def test_each_message_definition_parses_to_the_ros_distribution_own_definition(cls):
    # rosbags keeps the .msg files of each distribution; Humble's Range and Gid differ from Jazzy's
    store = HUMBLE if cls.__name__.endswith("Humble") else JAZZY
    name = ros_type_name(cls)
    if name not in store.fielddefs:
        pytest.skip(f"{name} is not in rosbags' store (tests/ros2/msgs/test_nav2_msgs.py checks it)")
    parsed = get_types_from_msg(message_definition(cls), name)
    for type_name, definition in parsed.items():
        assert definition == store.fielddefs[type_name], type_name
    assert set(parsed) >= {name}
    if name.startswith("rmw_dds_common/"):
        return  # rosbags hashes Gid's .msg char as char, rosidl as uint8 (see test_type_hash.py)
    # the hash of what a reader rebuilds from the definition is the type's own
    rebuilt = get_typestore(Stores.EMPTY)
    rebuilt.register(parsed)
    assert rebuilt.hash_rihs01(name) == type_hash(cls)
