"""std_msgs: the header of every stamped message (``std_msgs/msg/Header``) and colours (``std_msgs/msg/ColorRGBA``)."""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct, types

from bimnav.ros2.msgs.builtin_interfaces import Time


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    """When the data was taken (``stamp``) and the tf frame it is expressed in (``frame_id``)."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    """A colour, each channel in [0, 1] (``a`` 1: opaque)."""

    r: types.float32 = 0.0
    g: types.float32 = 0.0
    b: types.float32 = 0.0
    a: types.float32 = 0.0
