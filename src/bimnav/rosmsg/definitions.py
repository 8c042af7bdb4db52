"""ROS 2 message types as plain data, and the ``.msg`` text that MCAP files carry as their schemas.

A :class:`MessageType` is what a ``.msg`` file declares: the type's name, its constants and its fields in
order, each field a primitive (``float64``, ``string``, ``string<=256``, ``char``, ...) or another message
type, alone or as an array (``[N]``), a sequence (``[]``) or a bounded sequence (``[<=N]``).

:func:`message_definition` writes a type's schema text as rosbag2's MCAP storage plugin does (ros2/rosbag2,
``rosbag2_cpp`` ``local_message_definition_source.cpp``): the type's own ``.msg`` lines, then each type it
depends on (depth first, each once, in the sorted order of their names) after a line of 80 ``=`` and
``MSG: pkg/Name``. The lines are those of the ``.msg`` files without their comments and default values; a
type of the same package is named without its package, as the ``.msg`` files do.

>>> from bimnav.rosmsg import catalog
>>> print(message_definition(catalog.POSE_STAMPED))  # doctest: +NORMALIZE_WHITESPACE
std_msgs/Header header
Pose pose
<BLANKLINE>
================================================================================
MSG: geometry_msgs/Pose
Point position
Quaternion orientation
<BLANKLINE>
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
<BLANKLINE>
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
<BLANKLINE>
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
<BLANKLINE>
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
<BLANKLINE>
"""

from __future__ import annotations

import re
from dataclasses import dataclass

DELIMITER = "=" * 80
PRIMITIVES = frozenset({"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
                        "uint64", "float32", "float64", "string"})
_BOUNDED_STRING = re.compile(r"string<=[1-9]\d*")
_SHAPE = re.compile(r"|\[\]|\[[1-9]\d*\]|\[<=[1-9]\d*\]")
_TYPE_NAME = re.compile(r"[a-z][a-z0-9_]*/msg/[A-Z][A-Za-z0-9]*")


@dataclass(frozen=True)
class Field:
    """One field of a message type: its name, its value type (a primitive's name or a
    :class:`MessageType`) and its shape (``""``, ``"[]"``, ``"[N]"`` or ``"[<=N]"``)."""

    name: str
    type: str | MessageType
    shape: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.type, str) and self.type not in PRIMITIVES and not _BOUNDED_STRING.fullmatch(self.type):
            raise ValueError(f"field {self.name!r}: {self.type!r} is not a ROS 2 primitive type")
        if not _SHAPE.fullmatch(self.shape):
            raise ValueError(f"field {self.name!r}: {self.shape!r} is not an array or sequence shape")


@dataclass(frozen=True)
class MessageType:
    """A ROS 2 message type: ``pkg/msg/Name``, its fields in the order of its ``.msg`` file, and the
    constant lines of that file (``uint8 INFRARED=1``)."""

    name: str
    fields: tuple[Field, ...]
    constants: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not _TYPE_NAME.fullmatch(self.name):
            raise ValueError(f"{self.name!r} is not a ROS 2 message type name (pkg/msg/Name)")

    @property
    def package(self) -> str:
        return self.name.split("/")[0]

    @property
    def short_name(self) -> str:
        """``pkg/Name``, as ``.msg`` files and MCAP schemas of the ``ros2msg`` encoding name a type."""
        package, _, name = self.name.split("/")
        return f"{package}/{name}"


def msg_text(msg_type: MessageType) -> str:
    """The ``.msg`` file of one type: one line per constant and field, each ending in a newline."""
    lines = [*msg_type.constants, *(f"{_type_text(f, msg_type.package)}{f.shape} {f.name}" for f in msg_type.fields)]
    return "".join(line + "\n" for line in lines)


def message_definition(msg_type: MessageType) -> str:
    """The ``ros2msg`` schema text of ``msg_type``: its ``.msg`` lines, then each type it depends on."""
    seen: set[str] = set()

    def text_with_dependencies(current: MessageType) -> str:
        text = msg_text(current)
        for name, dependency in sorted(dependencies(current).items()):
            if name not in seen:
                seen.add(name)
                text += f"\n{DELIMITER}\nMSG: {name}\n" + text_with_dependencies(dependency)
        return text

    return text_with_dependencies(msg_type)


def dependencies(msg_type: MessageType) -> dict[str, MessageType]:
    """The message types ``msg_type``'s fields name, by ``pkg/Name``."""
    return {f.type.short_name: f.type for f in msg_type.fields if isinstance(f.type, MessageType)}


def _type_text(field: Field, package: str) -> str:
    if isinstance(field.type, str):
        return field.type
    return field.type.short_name.split("/")[1] if field.type.package == package else field.type.short_name
