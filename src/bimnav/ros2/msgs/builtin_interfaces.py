"""builtin_interfaces: the time stamp of every header (``builtin_interfaces/msg/Time``) and spans of time
(``builtin_interfaces/msg/Duration``)."""

from dataclasses import dataclass

from cyclonedds.idl import IdlStruct, types


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    """A point in time: ``sec`` whole seconds (may be negative) plus ``nanosec`` in [0, 1e9).

    bimnav.ros2.convert turns it into float seconds and back.
    """

    sec: types.int32 = 0
    nanosec: types.uint32 = 0


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    """A span of time: ``sec`` whole seconds plus ``nanosec`` in [0, 1e9) (a marker's ``lifetime``; 0: forever)."""

    sec: types.int32 = 0
    nanosec: types.uint32 = 0
