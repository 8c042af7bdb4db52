"""ROS 2's messages and conventions as plain values, without a middleware: what the ROS 2 wire
(:mod:`bimnav.ros2`), the MCAP mission log and Foxglove live share.

Nothing here imports Cyclone DDS, MCAP, Foxglove or a WebSocket library; numpy is the one dependency.

- :mod:`bimnav.rosmsg.values`: stamps, poses, scan angles, map cells and paths as the numbers of ROS messages.
- :mod:`bimnav.rosmsg.definitions`: message types as data (:class:`MessageType`) and their ``.msg`` text, the
  schemas of MCAP files (:func:`message_definition`).
- :mod:`bimnav.rosmsg.catalog`: the message types bimnav speaks.
- :mod:`bimnav.rosmsg.qos_profiles`: the QoS profiles (``SENSOR_DATA``, ``DEFAULT``, ``LATCHED``, ``TF``, ...).
- :mod:`bimnav.rosmsg.frames`: the REP 105 frame names.
- :mod:`bimnav.rosmsg.topics`: the topics bimnav writes and reads, with their types and QoS.
"""

from bimnav.rosmsg.definitions import Field, MessageType, message_definition
from bimnav.rosmsg.qos_profiles import QosProfile
from bimnav.rosmsg.topics import Topic

__all__ = ["Field", "MessageType", "QosProfile", "Topic", "message_definition"]
