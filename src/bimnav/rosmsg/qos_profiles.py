"""ROS 2 QoS profiles as values, and the text rosbag2 writes of them.

The profiles carry rmw's and tf2's names and values (ros2/rmw ``rmw/qos_profiles.h``; ros2/geometry2
``tf2_ros/qos.hpp``; Nav2's map_server latches ``/map`` the same way):

- ``SENSOR_DATA``: best effort, volatile, keep last 5 (rmw_qos_profile_sensor_data): ``scan``, ``imu``, UWB.
- ``DEFAULT``: reliable, volatile, keep last 10 (rmw_qos_profile_default): ``cmd_vel``, ``odom``, poses,
  paths, ``clock``.
- ``LATCHED``: reliable, transient local, keep last 1 (tf2's StaticBroadcasterQoS, map_server's ``map``):
  ``map``, ``tf_static``; a reader that joins later still gets the last sample.
- ``TF``: reliable, volatile, keep last 100 (tf2's DynamicBroadcasterQoS): ``tf``.
- ``TF_STATIC_LISTENER``: reliable, transient local, keep last 100 (tf2's StaticListenerQoS): reading
  ``tf_static``, where each broadcaster latches its own sample.

DDS matches a reader to a writer only if the writer offers at least what the reader asks: a reliable
reader takes no best-effort writer, a transient-local reader no volatile one. A best-effort volatile
reader takes every writer, which is why sensor streams are read with ``SENSOR_DATA``.
:func:`bimnav.ros2.qos.dds_qos` makes the Cyclone DDS QoS of a profile.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import StrEnum


class Reliability(StrEnum):
    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class Durability(StrEnum):
    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


@dataclass(frozen=True)
class QosProfile:
    """A ROS 2 QoS profile: reliability, durability and the history depth (``None``: keep all)."""

    reliability: Reliability
    durability: Durability
    depth: int | None

    def __post_init__(self) -> None:
        if self.depth is not None and self.depth < 1:
            raise ValueError(f"a QoS history depth is at least 1 (or None, keep all), got {self.depth}")

    def compatible_with_writer(self, writer: QosProfile) -> bool:
        """Whether a reader with this profile matches a writer with ``writer``'s (DDS's request/offer rule)."""
        reliable_enough = self.reliability == Reliability.BEST_EFFORT or writer.reliability == Reliability.RELIABLE
        durable_enough = self.durability == Durability.VOLATILE or writer.durability == Durability.TRANSIENT_LOCAL
        return reliable_enough and durable_enough


SENSOR_DATA = QosProfile(Reliability.BEST_EFFORT, Durability.VOLATILE, 5)
DEFAULT = QosProfile(Reliability.RELIABLE, Durability.VOLATILE, 10)
LATCHED = QosProfile(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 1)
TF = QosProfile(Reliability.RELIABLE, Durability.VOLATILE, 100)
TF_STATIC_LISTENER = QosProfile(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, 100)
# rmw_cyclonedds's ros_discovery_info: latched writer, keep-all reader (rmw_node.cpp, rmw_context_impl_s::init)
DISCOVERY_INFO_WRITER = LATCHED
DISCOVERY_INFO_READER = QosProfile(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, None)

# rmw's enums as rosbag2 writes them before version 9, and RMW_DURATION_INFINITE as {sec, nsec}
_RMW_HISTORY = {"keep_last": 1, "keep_all": 2}
_RMW_RELIABILITY = {Reliability.RELIABLE: 1, Reliability.BEST_EFFORT: 2}
_RMW_DURABILITY = {Durability.TRANSIENT_LOCAL: 1, Durability.VOLATILE: 2}
_INFINITE = {"sec": 9223372036, "nsec": 854775807}


def offered_qos_yaml(profiles: Iterable[QosProfile]) -> str:
    """``offered_qos_profiles`` as rosbag2 (metadata version 8) writes it: a YAML list of rmw QoS.

    >>> print(offered_qos_yaml([LATCHED]).splitlines()[:4])
    ['- history: 1', '  depth: 1', '  reliability: 1', '  durability: 1']
    """
    blocks = []
    for profile in profiles:
        history = "keep_all" if profile.depth is None else "keep_last"
        blocks.append(
            f"- history: {_RMW_HISTORY[history]}\n  depth: {profile.depth or 0}\n"
            f"  reliability: {_RMW_RELIABILITY[profile.reliability]}\n"
            f"  durability: {_RMW_DURABILITY[profile.durability]}\n"
            f"  deadline:\n    sec: {_INFINITE['sec']}\n    nsec: {_INFINITE['nsec']}\n"
            f"  lifespan:\n    sec: {_INFINITE['sec']}\n    nsec: {_INFINITE['nsec']}\n"
            f"  liveliness: 1\n"
            f"  liveliness_lease_duration:\n    sec: {_INFINITE['sec']}\n    nsec: {_INFINITE['nsec']}\n"
            f"  avoid_ros_namespace_conventions: false")
    return "\n".join(blocks)
