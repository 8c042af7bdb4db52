"""The Cyclone DDS QoS that rmw_cyclonedds makes of a ROS 2 QoS profile.

The profiles themselves (``SENSOR_DATA``, ``DEFAULT``, ``LATCHED``, ``TF``, ``TF_STATIC_LISTENER``, the
discovery topic's) are values of :mod:`bimnav.rosmsg.qos_profiles`, named here too so that the node's
users write ``qos.DEFAULT`` beside ``msgs.Twist``.
"""

from __future__ import annotations

from cyclonedds.qos import Policy, Qos
from cyclonedds.util import duration

from bimnav.rosmsg.qos_profiles import (
    DEFAULT,
    DISCOVERY_INFO_READER,
    DISCOVERY_INFO_WRITER,
    LATCHED,
    SENSOR_DATA,
    TF,
    TF_STATIC_LISTENER,
    Durability,
    QosProfile,
    Reliability,
)

__all__ = ["DEFAULT", "DISCOVERY_INFO_READER", "DISCOVERY_INFO_WRITER", "LATCHED", "SENSOR_DATA", "TF",
           "TF_STATIC_LISTENER", "Durability", "QosProfile", "Reliability", "dds_qos"]

_UNLIMITED = -1  # DDS_LENGTH_UNLIMITED


def dds_qos(profile: QosProfile, *, user_data: bytes = b"") -> Qos:
    """The Cyclone DDS QoS of a reader or writer with ``profile``, made as rmw_cyclonedds makes it
    (``create_readwrite_qos`` in rmw_cyclonedds_cpp/src/rmw_node.cpp): no autodispose, a reliable writer
    that may block without limit, a transient-local history kept by the durability service at the
    profile's depth, automatic liveliness, ``user_data`` (``typehash=RIHS01_…;``) and XCDR1, the only
    data representation rmw_cyclonedds accepts (serdata.cpp, ``create_sertype``)."""
    history = Policy.History.KeepAll if profile.depth is None else Policy.History.KeepLast(profile.depth)
    policies = [
        Policy.WriterDataLifecycle(autodispose=False),
        history,
        Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True))
        if profile.reliability == Reliability.RELIABLE else Policy.Reliability.BestEffort,
        Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)),
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.Userdata(data=user_data),
    ]
    if profile.durability == Durability.TRANSIENT_LOCAL:
        policies += [Policy.Durability.TransientLocal,
                     Policy.DurabilityService(cleanup_delay=0, history=history, max_samples=_UNLIMITED,
                                              max_instances=_UNLIMITED, max_samples_per_instance=_UNLIMITED)]
    else:
        policies.append(Policy.Durability.Volatile)
    return Qos(*policies)
