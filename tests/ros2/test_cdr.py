"""bimnav's ROS 2 messages give the CDR bytes of rosbags, an independent implementation of ROS 2's serializer.

Each sample is plain data (nested dicts and lists). The test builds the rosbags message from it with
rosbags' own field definitions, and the bimnav message from it with the dataclass fields, then
compares the bytes of both (encapsulation header included) and reads rosbags' bytes back with bimnav.
The samples hold empty and full sequences, strings of odd lengths (the padding before the next
8-byte value), negative numbers and float32 values that are not exact.
"""

from __future__ import annotations

import dataclasses
import typing

import numpy as np
import pytest
from cyclonedds.idl import IdlStruct
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Nodetype

from bimnav.ros2 import msgs
from bimnav.ros2.msgs import ros_type_name

STORES = {name: get_typestore(store) for name, store in
          [("humble", Stores.ROS2_HUMBLE), ("jazzy", Stores.ROS2_JAZZY), ("kilted", Stores.ROS2_KILTED)]}
HUMBLE_ONLY = {msgs.RangeHumble, msgs.GidHumble, msgs.NodeEntitiesInfoHumble, msgs.ParticipantEntitiesInfoHumble}
IRON_ON = {msgs.Range, msgs.Gid, msgs.NodeEntitiesInfo, msgs.ParticipantEntitiesInfo}
ALL_TYPES = [t for t in (getattr(msgs, name) for name in msgs.__all__) if isinstance(t, type) and issubclass(t, IdlStruct)]
NUMPY_TYPES = {"int8": np.int8, "uint8": np.uint8, "int32": np.int32, "uint32": np.uint32,
               "float32": np.float32, "float64": np.float64}

STAMP = {"sec": -3, "nanosec": 999_999_999}
HEADER = {"stamp": STAMP, "frame_id": "odom_x"}  # 7 bytes with its NUL: the next double needs padding
POSE = {"position": {"x": 1.5, "y": -2.25, "z": 0.1}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.38268343, "w": 0.9238795}}
TWIST = {"linear": {"x": 0.5, "y": -0.1, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": -0.75}}
COVARIANCE = [float(i) - 17.5 for i in range(36)]
TRANSFORM = {"header": {"stamp": {"sec": 12, "nanosec": 5}, "frame_id": "map"},
             "child_frame_id": "odom", "transform": {"translation": {"x": 3.0, "y": -4.0, "z": 0.0},
                                                     "rotation": {"x": 0.0, "y": 0.0, "z": -0.5, "w": 0.8660254}}}
GID = bytes(range(1, 17))
COLOR = {"r": 0.85, "g": 0.84, "b": 0.8, "a": 0.3}
MARKER = {"header": {"stamp": STAMP, "frame_id": "map"}, "ns": "Level 1/IfcWall", "id": 4, "type": 11,
          "pose": POSE, "scale": {"x": 1.0, "y": 1.0, "z": 1.0}, "color": COLOR, "lifetime": {"sec": 0, "nanosec": 0},
          "frame_locked": True, "points": [{"x": 1.0, "y": 2.0, "z": 0.0}, {"x": -3.5, "y": 2.0, "z": 2.7},
                                           {"x": 1e-3, "y": 4.0, "z": 2.7}],
          "colors": [COLOR], "texture_resource": "", "uv_coordinates": [{"u": 0.5, "v": 1.0}], "text": "odd",
          "mesh_resource": "embedded://m", "mesh_file": {"filename": "m.stl", "data": b"\x01\x02"},
          "mesh_use_embedded_materials": True}


def samples(msg_type: type) -> list[dict]:
    """Plain-data samples of one type (fields left out take their zero value)."""
    name = ros_type_name(msg_type)
    full = {
        "builtin_interfaces/msg/Time": {"sec": -7, "nanosec": 123_456_789},
        "std_msgs/msg/Header": HEADER,
        "geometry_msgs/msg/Vector3": {"x": -1.0, "y": 2.5, "z": 1e-9},
        "geometry_msgs/msg/Point": {"x": 4.0, "y": -5.5, "z": 6.25},
        "geometry_msgs/msg/Quaternion": POSE["orientation"],
        "geometry_msgs/msg/Pose": POSE,
        "geometry_msgs/msg/PoseStamped": {"header": HEADER, "pose": POSE},
        "geometry_msgs/msg/PoseWithCovariance": {"pose": POSE, "covariance": COVARIANCE},
        "geometry_msgs/msg/PoseWithCovarianceStamped": {"header": {"stamp": STAMP, "frame_id": "m"},
                                                        "pose": {"pose": POSE, "covariance": COVARIANCE}},
        "geometry_msgs/msg/Twist": TWIST,
        "geometry_msgs/msg/TwistStamped": {"header": {"stamp": STAMP, "frame_id": "base_link"}, "twist": TWIST},
        "geometry_msgs/msg/TwistWithCovariance": {"twist": TWIST, "covariance": COVARIANCE[::-1]},
        "geometry_msgs/msg/Transform": TRANSFORM["transform"],
        "geometry_msgs/msg/TransformStamped": TRANSFORM,
        "nav_msgs/msg/Odometry": {"header": {"stamp": STAMP, "frame_id": "odom"}, "child_frame_id": "base_link",
                                  "pose": {"pose": POSE, "covariance": COVARIANCE},
                                  "twist": {"twist": TWIST, "covariance": COVARIANCE[::-1]}},
        "nav_msgs/msg/MapMetaData": {"map_load_time": STAMP, "resolution": 0.05, "width": 3, "height": 2,
                                     "origin": POSE},
        "nav_msgs/msg/OccupancyGrid": {"header": {"stamp": STAMP, "frame_id": "map"},
                                       "info": {"resolution": 0.1, "width": 3, "height": 2, "origin": POSE},
                                       "data": [0, 100, -1, 0, 0, 100]},
        "nav_msgs/msg/Path": {"header": {"stamp": STAMP, "frame_id": "map"},
                              "poses": [{"header": HEADER, "pose": POSE},
                                        {"header": {"stamp": STAMP, "frame_id": "ab"}, "pose": POSE}]},
        "sensor_msgs/msg/LaserScan": {"header": {"stamp": STAMP, "frame_id": "laser"}, "angle_min": -3.1,
                                      "angle_max": 3.1, "angle_increment": 0.0174533, "time_increment": 1e-5,
                                      "scan_time": 0.1, "range_min": 0.05, "range_max": 30.0,
                                      "ranges": [1.0, float("inf"), 2.5, 0.333], "intensities": []},
        "sensor_msgs/msg/Imu": {"header": {"stamp": STAMP, "frame_id": "imu_link"}, "orientation": POSE["orientation"],
                                "orientation_covariance": [-1.0] + [0.0] * 8,
                                "angular_velocity": {"x": 0.01, "y": -0.02, "z": 0.3},
                                "angular_velocity_covariance": [float(i) for i in range(9)],
                                "linear_acceleration": {"x": 0.0, "y": 0.0, "z": 9.81},
                                "linear_acceleration_covariance": [0.5] * 9},
        "sensor_msgs/msg/Range": {"header": {"stamp": STAMP, "frame_id": "B7"}, "radiation_type": 255,
                                  "field_of_view": 6.2831855, "min_range": 0.1, "max_range": 50.0, "range": 7.125,
                                  "variance": 0.01},
        "tf2_msgs/msg/TFMessage": {"transforms": [TRANSFORM, {**TRANSFORM, "child_frame_id": "base_link"}]},
        "rosgraph_msgs/msg/Clock": {"clock": STAMP},
        "builtin_interfaces/msg/Duration": {"sec": 3, "nanosec": 7},
        "std_msgs/msg/ColorRGBA": COLOR,
        "sensor_msgs/msg/CompressedImage": {"header": HEADER, "format": "png", "data": b"\x89PNG\x00"},
        "visualization_msgs/msg/UVCoordinate": {"u": 0.25, "v": 0.1},
        "visualization_msgs/msg/MeshFile": {"filename": "a.dae", "data": b"xyz"},
        "visualization_msgs/msg/Marker": MARKER,
        "visualization_msgs/msg/MarkerArray": {"markers": [MARKER, {**MARKER, "ns": "Level 2/IfcSlab", "id": 1,
                                                                    "points": []}]},
        "rmw_dds_common/msg/Gid": {"data": GID},
        "rmw_dds_common/msg/NodeEntitiesInfo": {"node_namespace": "/t", "node_name": "bimnav",
                                                "reader_gid_seq": [{"data": GID}], "writer_gid_seq": []},
        "rmw_dds_common/msg/ParticipantEntitiesInfo": {
            "gid": {"data": GID}, "node_entities_info_seq": [
                {"node_namespace": "/", "node_name": "a", "reader_gid_seq": [], "writer_gid_seq": [{"data": GID}] * 2},
                {"node_namespace": "/robot", "node_name": "bimnav_twin", "reader_gid_seq": [{"data": GID}],
                 "writer_gid_seq": []}]},
    }[name]
    if msg_type in HUMBLE_ONLY:
        full = _humble(full)
    return [{}, full]


def _humble(value):
    """A sample of an Iron type in its Humble form: no Range.variance, 24-byte GIDs."""
    if isinstance(value, dict):
        return {k: _humble(v) for k, v in value.items() if k != "variance"}
    if isinstance(value, list):
        return [_humble(v) for v in value]
    return value + bytes(8) if isinstance(value, bytes) else value


def store_for(msg_type: type, distro: str):
    return STORES["humble" if msg_type in HUMBLE_ONLY else distro]


def to_rosbags(store, typename: str, plain: dict):
    """The rosbags message of ``typename`` holding ``plain`` (missing fields: zero, empty)."""
    _, fields = store.fielddefs[typename]
    return store.types[typename](**{name: _rosbags_value(store, desc, plain.get(name)) for name, desc in fields})


def _rosbags_value(store, desc, value):
    kind, rest = desc
    if kind == Nodetype.NAME:
        return to_rosbags(store, rest, value or {})
    if kind == Nodetype.BASE:
        base = rest[0]
        if base == "string":
            return value or ""
        return value if value is not None else (0.0 if base.startswith("float") else 0)
    (element_kind, element), count = rest
    if element_kind == Nodetype.NAME:
        return [to_rosbags(store, element, v) for v in (value or [])]
    base = element[0]
    if value is None:
        value = [0] * count if kind == Nodetype.ARRAY else []
    if isinstance(value, bytes):
        value = list(value)
    return np.array(value, dtype=np.uint8 if base == "char" else NUMPY_TYPES[base])


def to_bimnav(msg_type: type, plain: dict):
    """The bimnav message holding ``plain``, built from the dataclass fields (a missing field is zero or
    empty, not the .msg default: the rosbags side knows no defaults such as Quaternion's w = 1)."""
    hints = typing.get_type_hints(msg_type, include_extras=True)
    values = {}
    for f in dataclasses.fields(msg_type):
        nested, is_sequence = _nested(hints[f.name])
        value = plain.get(f.name)
        if nested is not None and is_sequence:
            values[f.name] = [to_bimnav(nested, v) for v in (value or [])]
        elif nested is not None:
            values[f.name] = to_bimnav(nested, value or {})
        else:
            values[f.name] = value if value is not None else _zero(f)
    return msg_type(**values)


def _nested(hint) -> tuple[type | None, bool]:
    """``(message class, in a sequence?)`` of a field; ``(None, False)`` for a primitive field."""
    if dataclasses.is_dataclass(hint):
        return hint, False
    args = typing.get_args(hint)
    subtype = getattr(args[1], "subtype", None) if len(args) == 2 else None
    return (subtype, True) if dataclasses.is_dataclass(subtype) else (None, False)


def _zero(f: dataclasses.Field):
    default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
    return type(default)() if not isinstance(default, list | bytes) else type(default)(len(default)) if \
        isinstance(default, bytes) else [0.0] * len(default)


def plain(value):
    """A bimnav or rosbags message as nested dicts of Python values (numpy arrays as lists)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name))
                for f in dataclasses.fields(value) if f.name[0].islower()}  # not __msgtype__ nor constants
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    return value


CASES = [pytest.param(t, i, distro, id=f"{t.__name__}-{'full' if i else 'empty'}-{distro}")
         for t in ALL_TYPES for i in (0, 1) for distro in (["humble"] if t in HUMBLE_ONLY else
                                                           ["jazzy", "kilted"] if t in IRON_ON else
                                                           ["humble", "jazzy", "kilted"])]


@pytest.mark.parametrize(("msg_type", "index", "distro"), CASES)
def test_bimnav_bytes_equal_rosbags_bytes(msg_type, index, distro):
    store = store_for(msg_type, distro)
    sample = samples(msg_type)[index]
    theirs = bytes(store.serialize_cdr(to_rosbags(store, ros_type_name(msg_type), sample), ros_type_name(msg_type)))
    ours = to_bimnav(msg_type, sample).serialize()
    assert theirs[:4] == b"\x00\x01\x00\x00"  # CDR, little endian
    assert ours.hex(" ", 4) == theirs.hex(" ", 4)


@pytest.mark.parametrize(("msg_type", "index", "distro"), CASES)
def test_bimnav_reads_what_rosbags_wrote(msg_type, index, distro):
    store = store_for(msg_type, distro)
    sample = samples(msg_type)[index]
    written = to_rosbags(store, ros_type_name(msg_type), sample)
    read = msg_type.deserialize(bytes(store.serialize_cdr(written, ros_type_name(msg_type))))
    assert isinstance(read, msg_type)
    expected = plain(written)
    assert _float32_equal(plain(read), expected), (plain(read), expected)


def _float32_equal(a, b) -> bool:
    """Equal, floats compared as float32 where the rosbags side rounded them to float32 already."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_float32_equal(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_float32_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return float(a) == float(b) or np.float32(a) == np.float32(b)
    return a == b


@pytest.mark.parametrize("msg_type", ALL_TYPES, ids=lambda t: t.__name__)
def test_field_names_and_order_are_those_of_the_msg_file(msg_type):
    store = store_for(msg_type, "jazzy")
    _, fields = store.fielddefs[ros_type_name(msg_type)]
    assert [f.name for f in dataclasses.fields(msg_type)] == [name for name, _ in fields]


def test_dds_type_names_follow_the_ros2_mapping():
    assert msgs.Twist.__idl_typename__ == "geometry_msgs::msg::dds_::Twist_"
    assert msgs.ParticipantEntitiesInfo.__idl_typename__ == "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
    assert {ros_type_name(t) for t in ALL_TYPES} >= {
        "builtin_interfaces/msg/Time", "std_msgs/msg/Header", "geometry_msgs/msg/PoseWithCovarianceStamped",
        "nav_msgs/msg/OccupancyGrid", "sensor_msgs/msg/LaserScan", "tf2_msgs/msg/TFMessage", "rosgraph_msgs/msg/Clock"}


def test_fixed_arrays_have_no_length_prefix_and_sequences_do():
    empty = msgs.PoseWithCovariance().serialize()
    assert len(empty) == 4 + 7 * 8 + 36 * 8  # header, pose, covariance: no count before the 36 doubles
    grid = msgs.OccupancyGrid(data=[1, -1, 100]).serialize()
    assert grid[-7:] == b"\x03\x00\x00\x00\x01\xff\x64"  # count 3, then the int8 values
    frame = msgs.Header(frame_id="map").serialize()
    assert frame[4 + 8:] == b"\x04\x00\x00\x00map\x00"  # a string's length counts its NUL


def test_defaults_are_those_of_the_msg_files():
    assert msgs.Quaternion() == msgs.Quaternion(0.0, 0.0, 0.0, 1.0)
    assert msgs.Pose().orientation.w == 1.0
    assert msgs.PoseWithCovariance().covariance == [0.0] * 36
    assert msgs.Imu().orientation_covariance == [0.0] * 9


def test_only_range_and_the_gid_messages_differ_between_humble_jazzy_and_kilted():
    names = {ros_type_name(t) for t in ALL_TYPES}
    differ = {name for name in names
              if len({repr(store.fielddefs[name][1]) for store in STORES.values()}) > 1}
    assert differ == {"sensor_msgs/msg/Range", "rmw_dds_common/msg/Gid"}
    # in their constants only (not on the wire): Marker's ARROW_STRIP, from Jazzy
    constants = {name for name in names if len({repr(store.fielddefs[name][0]) for store in STORES.values()}) > 1}
    assert constants == {"visualization_msgs/msg/Marker"}


def test_a_custom_msg_registered_from_text_reads_as_bimnav_wrote_it():
    # the .msg texts of rmw_dds_common (ros2/rmw_dds_common, rolling), registered anew: the store's own
    # copy is not the oracle of its own field order here.
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg("char[16] data", "rmw_dds_common/msg/Gid"))
    store.register(get_types_from_msg("string<=256 node_namespace\nstring<=256 node_name\n"
                                      "Gid[] reader_gid_seq\nGid[] writer_gid_seq", "rmw_dds_common/msg/NodeEntitiesInfo"))
    store.register(get_types_from_msg("Gid gid\nNodeEntitiesInfo[] node_entities_info_seq",
                                      "rmw_dds_common/msg/ParticipantEntitiesInfo"))
    sample = samples(msgs.ParticipantEntitiesInfo)[1]
    name = "rmw_dds_common/msg/ParticipantEntitiesInfo"
    theirs = bytes(store.serialize_cdr(to_rosbags(store, name, sample), name))
    assert to_bimnav(msgs.ParticipantEntitiesInfo, sample).serialize() == theirs
