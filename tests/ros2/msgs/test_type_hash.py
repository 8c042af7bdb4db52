"""bimnav's RIHS01 type hashes (REP 2011) equal those of rosbags and of a real ROS 2 installation."""

from __future__ import annotations

import pytest
from cyclonedds.idl import IdlStruct
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bimnav.ros2 import msgs
from bimnav.ros2.msgs import ros_type_name, type_hash

JAZZY = get_typestore(Stores.ROS2_JAZZY)
HUMBLE = get_typestore(Stores.ROS2_HUMBLE)
RMW_DDS_COMMON = {msgs.Gid, msgs.NodeEntitiesInfo, msgs.ParticipantEntitiesInfo, msgs.GidHumble,
                  msgs.NodeEntitiesInfoHumble, msgs.ParticipantEntitiesInfoHumble}
TYPES = [t for t in (getattr(msgs, n) for n in msgs.__all__) if isinstance(t, type) and issubclass(t, IdlStruct)]


@pytest.mark.parametrize("msg_type", [t for t in TYPES if t not in RMW_DDS_COMMON], ids=lambda t: t.__name__)
def test_type_hash_equals_rosbags(msg_type):
    store = HUMBLE if msg_type is msgs.RangeHumble else JAZZY
    assert type_hash(msg_type) == store.hash_rihs01(ros_type_name(msg_type))


def test_type_hashes_equal_those_a_jazzy_installation_prints():
    # `ros2 topic info --verbose /cmd_vel` on Jazzy ("Topic type hash: ..."), and the hashes rosidl
    # generates into geometry_msgs and nav_msgs
    assert type_hash(msgs.Twist) == "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
    assert type_hash(msgs.PoseStamped) == "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
    assert type_hash(msgs.Odometry) == "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"


@pytest.mark.parametrize(("msg_type", "gid_size"), [(msgs.ParticipantEntitiesInfo, 16), (msgs.NodeEntitiesInfo, 16),
                                                    (msgs.Gid, 16), (msgs.ParticipantEntitiesInfoHumble, 24)],
                         ids=lambda v: getattr(v, "__name__", str(v)))
def test_rmw_dds_common_hashes_read_char_as_uint8_like_rosidl(msg_type, gid_size):
    # Gid.msg says `char[16] data`; rosidl_adapter turns a .msg char into an IDL uint8 (MSG_TYPE_TO_IDL in
    # rosidl_adapter/msg/__init__.py) before the type description is hashed, while rosbags' own store
    # hashes it as FIELD_TYPE_CHAR. So the .msg texts are registered here with the uint8 that rosidl hashes.
    store = get_typestore(Stores.EMPTY)
    for name, text in [("Gid", f"uint8[{gid_size}] data"),
                       ("NodeEntitiesInfo", "string<=256 node_namespace\nstring<=256 node_name\n"
                                            "Gid[] reader_gid_seq\nGid[] writer_gid_seq"),
                       ("ParticipantEntitiesInfo", "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq")]:
        store.register(get_types_from_msg(text, f"rmw_dds_common/msg/{name}"))
    assert type_hash(msg_type) == store.hash_rihs01(ros_type_name(msg_type))
    assert type_hash(msg_type) != (HUMBLE if gid_size == 24 else JAZZY).hash_rihs01(ros_type_name(msg_type))


def test_a_type_name_that_is_not_ros2s_is_refused():
    from dataclasses import dataclass

    from cyclonedds.idl import IdlStruct

    @dataclass
    class Plain(IdlStruct, typename="Plain"):
        x: int = 0

    with pytest.raises(ValueError, match="not a ROS 2 DDS type name"):
        ros_type_name(Plain)
