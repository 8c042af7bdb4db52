"""bimnav on the ROS 2 wire, without a ROS installation: Cyclone DDS speaking as rmw_cyclonedds does.

The only package that imports ``cyclonedds`` (the optional extra ``bimnav[ros2]``). Its parts:

- :mod:`bimnav.ros2.msgs`: the ROS 2 message types, byte for byte as ROS 2 serializes them, their
  type hashes and ``.msg`` text; :class:`~bimnav.ros2.msgs.Distro` for the two that differ between
  distributions.
- :mod:`bimnav.ros2.qos`: the QoS profiles (``SENSOR_DATA``, ``DEFAULT``, ``LATCHED``, ``TF``, ...) as
  Cyclone DDS QoS.
- :mod:`bimnav.ros2.names`: topic names and namespaces, ``ROS_DOMAIN_ID``.
- :mod:`bimnav.ros2.node`: :class:`Node` with its :class:`Publisher` and :class:`Subscription`.
- :mod:`bimnav.ros2.convert`: bimnav's values to messages and back.

What needs no DDS (message values, ``.msg`` text, QoS profiles, REP 105 frames, the topic table) is
:mod:`bimnav.rosmsg`, which the MCAP log and Foxglove live share.

docs/ros2.md lists the topics, types, QoS, frames and network settings.
"""

try:
    import cyclonedds  # noqa: F401
except ImportError as missing:  # the extra is optional: say how to get it, as one line
    from bimnav.errors import MissingExtraError

    raise MissingExtraError("bimnav's ROS 2 support", "Cyclone DDS", "ros2") from missing

from bimnav.ros2.node import Node, Publisher, Subscription

__all__ = ["Node", "Publisher", "Subscription"]
