"""A message class's :class:`~bimnav.rosmsg.MessageType`: what its ``.msg`` file declares, read from the class.

The fields come from the class's annotations (Cyclone DDS's types: ``types.float64``, ``types.array[T, n]``,
``types.sequence[T]``, ``types.bounded_str[n]``, nested structs), in their order; what the classes cannot
say comes from two small tables: the constants of the ``.msg`` files, and the fields the ``.msg`` files
declare as ``char``, which reach DDS (and the classes) as ``uint8``. :func:`message_definition` is the
schema text an MCAP file of the type carries (:func:`bimnav.rosmsg.message_definition`).

>>> from bimnav.ros2.msgs import Gid
>>> message_definition(Gid)
'char[16] data\\n'
"""

from __future__ import annotations

from functools import cache
from typing import Any

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, bounded_str, sequence

from bimnav.ros2.msgs._idl import element, field_hints, marker
from bimnav.ros2.msgs.type_hash import ros_type_name
from bimnav.rosmsg import catalog, definitions
from bimnav.rosmsg.definitions import Field, MessageType

# The constants of the .msg files of bimnav's types (their fields come from the classes)
_CONSTANTS = {"sensor_msgs/msg/Range": ("uint8 ULTRASOUND=0", "uint8 INFRARED=1"),
              "visualization_msgs/msg/Marker": catalog.MARKER.constants}
# Fields the .msg files declare as char, which reaches DDS (and the classes) as uint8
_CHAR_FIELDS = {("rmw_dds_common/msg/Gid", "data")}


@cache
def message_type(msg_type: type[IdlStruct]) -> MessageType:
    """The plain description of a message class: its ROS name, constants and fields."""
    name = ros_type_name(msg_type)
    fields = []
    for field_name, hint in field_hints(msg_type).items():
        value_type = _value_type(element(hint))
        if (name, field_name) in _CHAR_FIELDS and value_type == "uint8":
            value_type = "char"
        fields.append(Field(field_name, value_type, _shape(hint)))
    return MessageType(name, tuple(fields), _CONSTANTS.get(name, ()))


def message_definition(msg_type: type[IdlStruct]) -> str:
    """The ``ros2msg`` schema text of a message class, as rosbag2 writes it into MCAP."""
    return definitions.message_definition(message_type(msg_type))


def _shape(hint: Any) -> str:
    annotation = marker(hint)
    if isinstance(annotation, array):
        return f"[{annotation.length}]"
    if isinstance(annotation, sequence):
        return f"[<={annotation.max_length}]" if annotation.max_length is not None else "[]"
    return ""


def _value_type(hint: Any) -> str | MessageType:
    if isinstance(hint, type) and issubclass(hint, IdlStruct):
        return message_type(hint)
    if hint is str:
        return "string"
    if hint is bool:
        return "bool"
    annotation = marker(hint)
    if isinstance(annotation, bounded_str):
        return f"string<={annotation.max_length}"
    if isinstance(annotation, str) and annotation in definitions.PRIMITIVES:
        return annotation
    raise TypeError(f"no .msg field type for {hint!r}")
