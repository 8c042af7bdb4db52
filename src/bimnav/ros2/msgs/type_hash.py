"""ROS 2 type names and type hashes (REP 2011's RIHS01) of the message classes.

From Iron on, every ROS 2 endpoint advertises ``typehash=RIHS01_<sha256>;`` in its DDS USER_DATA, and
``ros2 topic info --verbose`` shows it. The hash is the SHA-256 of the type's description (its fields'
names and types, and those of every type it nests, sorted by name) written as JSON, as
``rosidl_generator_type_description.calculate_type_hash`` writes it (ros2/rosidl,
rosidl_generator_type_description/__init__.py): default values left out, separators ``", "`` and ``": "``.

rmw_cyclonedds only records the hash in its graph cache; endpoints match on topic name, DDS type name
and QoS alone (see docs/ros2.md), so a wrong or missing hash does not cut a connection.

>>> from bimnav.ros2.msgs import Twist
>>> ros_type_name(Twist)
'geometry_msgs/msg/Twist'
>>> type_hash(Twist)  # what `ros2 topic info -v /cmd_vel` prints on Jazzy
'RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a'
"""

from __future__ import annotations

import hashlib
import json
import re
from functools import cache
from typing import Any

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, bounded_str, sequence

from bimnav.ros2.msgs._idl import element, field_hints, marker

# type_description_interfaces/msg/FieldType.msg: the value types; an array adds 48, a bounded
# sequence 96, an unbounded sequence 144.
_FIELD_TYPE_IDS = {
    "int8": 2, "uint8": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7, "int64": 8, "uint64": 9,
    "float32": 10, "float64": 11, "bool": 15, "string": 17, "bounded_string": 21,
}
_NESTED_TYPE = 1
_DDS_TYPE_NAME = re.compile(r"(\w+)::(msg|srv|action)::dds_::(\w+)_")
_ARRAY, _BOUNDED_SEQUENCE, _UNBOUNDED_SEQUENCE = 48, 96, 144


def ros_type_name(msg_type: type[IdlStruct]) -> str:
    """``pkg/msg/Name`` of a message class whose DDS type name is ``pkg::msg::dds_::Name_``."""
    dds_name: str = msg_type.__idl_typename__
    match = _DDS_TYPE_NAME.fullmatch(dds_name)
    if match is None:
        raise ValueError(f"{dds_name!r} is not a ROS 2 DDS type name (pkg::msg::dds_::Name_)")
    return "/".join(match.groups())


@cache
def type_hash(msg_type: type[IdlStruct]) -> str:
    """The RIHS01 type hash of a message class (``RIHS01_`` and 64 hex digits)."""
    text = json.dumps(type_description(msg_type), ensure_ascii=True, allow_nan=False, separators=(", ", ": "))
    return "RIHS01_" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def type_description(msg_type: type[IdlStruct]) -> dict[str, Any]:
    """The hashed form of the type's description: ``{"type_description": ..., "referenced_type_descriptions":
    [...]}``, each ``{"type_name", "fields": [{"name", "type": {"type_id", "capacity", "string_capacity",
    "nested_type_name"}}]}``, the referenced types sorted by name."""
    referenced: dict[str, dict[str, Any]] = {}
    pending = [msg_type]
    while pending:
        current = pending.pop()
        for nested in _nested_types(current):
            if ros_type_name(nested) not in referenced:
                referenced[ros_type_name(nested)] = _individual(nested)
                pending.append(nested)
    return {"type_description": _individual(msg_type),
            "referenced_type_descriptions": [referenced[name] for name in sorted(referenced)]}


def _individual(msg_type: type[IdlStruct]) -> dict[str, Any]:
    return {"type_name": ros_type_name(msg_type),
            "fields": [{"name": name, "type": _field_type(hint)} for name, hint in field_hints(msg_type).items()]}


def _nested_types(msg_type: type[IdlStruct]) -> list[type[IdlStruct]]:
    found = []
    for hint in field_hints(msg_type).values():
        nested = element(hint)
        if isinstance(nested, type) and issubclass(nested, IdlStruct):
            found.append(nested)
    return found


def _field_type(hint: Any) -> dict[str, Any]:
    shape = marker(hint)
    capacity, offset = 0, 0
    if isinstance(shape, array):
        capacity, offset = shape.length, _ARRAY
    elif isinstance(shape, sequence):
        bounded = shape.max_length is not None
        capacity, offset = (shape.max_length or 0), (_BOUNDED_SEQUENCE if bounded else _UNBOUNDED_SEQUENCE)
    type_id, string_capacity, nested_name = _value_type(element(hint))
    return {"type_id": type_id + offset, "capacity": capacity, "string_capacity": string_capacity,
            "nested_type_name": nested_name}


def _value_type(hint: Any) -> tuple[int, int, str]:
    """``(type id, string capacity, nested type name)`` of a single value's type."""
    if isinstance(hint, type) and issubclass(hint, IdlStruct):
        return _NESTED_TYPE, 0, ros_type_name(hint)
    if hint is str:
        return _FIELD_TYPE_IDS["string"], 0, ""
    if hint is bool:
        return _FIELD_TYPE_IDS["bool"], 0, ""
    annotation = marker(hint)
    if isinstance(annotation, bounded_str):
        return _FIELD_TYPE_IDS["bounded_string"], annotation.max_length, ""
    if isinstance(annotation, str) and annotation in _FIELD_TYPE_IDS:
        return _FIELD_TYPE_IDS[annotation], 0, ""
    raise TypeError(f"no ROS 2 field type for {hint!r}")
