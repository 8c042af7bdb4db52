"""Record a live DDS session to MCAP as ``ros2 bag record -s mcap`` does: the ROS 2 profile.

What a file holds, as rosbag2's MCAP storage plugin writes it (ros2/rosbag2, ``rosbag2_storage_mcap``
``mcap_storage.cpp`` and ``rosbag2_cpp`` ``local_message_definition_source.cpp``):

- the header's profile ``ros2``; one schema per type, named ``pkg/msg/Name``, encoding ``ros2msg``, its
  data the type's ``.msg`` text followed by each type it depends on, written from the message classes
  themselves (:func:`bimnav.ros2.msgs.describe.message_definition`, :mod:`bimnav.rosmsg.definitions`).
- one channel per topic, message encoding ``cdr``, with the metadata ``offered_qos_profiles`` (the QoS
  of the writers matched when the first message came, as rosbag2 version 8 writes it) and
  ``topic_type_hash`` (RIHS01, REP 2011);
- each sample's bytes exactly as they came off the wire (CDR with its 4-byte encapsulation header),
  log time = when it was taken from the reader, publish time = its ``header.stamp`` when the type has
  a header, the writer's DDS source timestamp otherwise;
- a metadata record ``rosbag2`` with ``ROS_DISTRO``.

A path ending in ``.mcap`` is that one file (``ros2 bag play FILE.mcap``, Foxglove, ``rosbags``' readers
open it); any other path is a rosbag2 directory, ``DIR/DIR_0.mcap`` beside a ``metadata.yaml`` (version
8) written on :meth:`Recorder.close`, as ``ros2 bag record -s mcap -o DIR`` leaves it.

Thread safety: samples are written from Cyclone DDS listener threads under one lock; :meth:`close`
may be called from any thread.
"""

from __future__ import annotations

import json
import struct
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from cyclonedds._clayer import ddspy_take
from cyclonedds.core import InstanceState, Listener, SampleState, ViewState
from cyclonedds.idl import IdlStruct
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from mcap.writer import CompressionType, Writer

from bimnav._version import __version__
from bimnav.ros2 import node as node_module
from bimnav.ros2.msgs import Header, ros_type_name, type_hash
from bimnav.ros2.msgs._idl import field_hints
from bimnav.ros2.msgs.describe import message_definition
from bimnav.rosmsg.qos_profiles import Durability, QosProfile, Reliability, offered_qos_yaml

METADATA_VERSION = 8
_TAKE_MASK = SampleState.Any | ViewState.Any | InstanceState.Any

Topic = tuple[str, type[IdlStruct], QosProfile]


# --- QoS as rosbag2 writes it --------------------------------------------------------------------------

def _profile_of(dds_qos: Qos, fallback: QosProfile) -> QosProfile:
    """The ROS 2 profile of a matched writer's DDS QoS. Discovery carries its reliability and
    durability; a writer's history is its own, so the depth is ``fallback``'s."""
    reliability, durability = fallback.reliability, fallback.durability
    policies = {type(policy).__qualname__.split(".")[-1]: policy for policy in dds_qos}
    offered_reliability = policies.get("Reliable") or policies.get("BestEffort")
    if isinstance(offered_reliability, Policy.Reliability.Reliable):
        reliability = Reliability.RELIABLE
    elif offered_reliability is not None:
        reliability = Reliability.BEST_EFFORT
    if policies.get("TransientLocal") is not None:
        durability = Durability.TRANSIENT_LOCAL
    elif policies.get("Volatile") is not None:
        durability = Durability.VOLATILE
    return QosProfile(reliability, durability, fallback.depth)


# --- the recorder --------------------------------------------------------------------------------------

@dataclass
class _Channel:
    topic: str
    msg_type: type[IdlStruct]
    profile: QosProfile
    stamp_of: Callable[[bytes], int | None]
    reader: DataReader | None = None
    subscription: node_module.Subscription[Any] | None = None
    channel_id: int | None = None
    offered: tuple[QosProfile, ...] = ()
    count: int = 0


class Recorder:
    """Subscribe to ``topics`` (``(ros_topic, msg_type, qos_profile)``, names relative to ``node``'s
    namespace) on ``node`` and write every sample to ``path`` as it arrives, until :meth:`close`.

    The readers belong to the node (``ros2 node info`` lists them); a latched topic's last sample
    arrives when its writer is matched, even if it was published before the recorder started.
    Use it as a context manager, or call :meth:`close`; the file is complete only after it.
    """

    def __init__(self, node: node_module.Node, topics: Sequence[Topic], path: str | Path) -> None:
        path = Path(path)
        self._node = node
        self._lock = threading.Lock()
        self._closed = False
        if path.suffix == ".mcap":
            self.directory: Path | None = None
            self.mcap_path = path
        else:
            self.directory = path
            path.mkdir(parents=True, exist_ok=False)  # as ros2 bag record, never into an existing bag
            self.mcap_path = path / f"{path.name}_0.mcap"
        self._stream: IO[bytes] = open(self.mcap_path, "wb")
        self._writer = Writer(self._stream, compression=CompressionType.NONE)  # rosbag2's default: chunks, none
        self._writer.start(profile="ros2", library=f"bimnav {__version__}")
        self._schemas: dict[str, int] = {}
        self._first_ns: int | None = None
        self._last_ns = 0
        self._channels = [_Channel(node.topic_name(name), msg_type, profile, _stamp_reader(msg_type))
                          for name, msg_type, profile in topics]
        if len({c.topic for c in self._channels}) != len(self._channels):
            raise ValueError("each topic is recorded once")
        for channel in self._channels:
            self._subscribe(channel)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def message_counts(self) -> dict[str, int]:
        """How many samples of each topic were written so far."""
        with self._lock:
            return {c.topic: c.count for c in self._channels}

    def wait_for_publishers(self, count: int = 1, *, timeout_s: float) -> bool:
        """Wait until every topic's reader is matched with at least ``count`` writers; False if
        ``timeout_s`` passes first. Samples a writer sends before its reader matched it are not heard
        (but a latched topic's last one is)."""
        return node_module._wait_until(
            lambda: all(c.subscription is not None and c.subscription.publisher_count >= count
                        for c in self._channels), timeout_s)

    def wait_for_counts(self, counts: Mapping[str, int], *, timeout_s: float) -> bool:
        """Wait until at least ``counts[topic]`` samples of each topic were written (full topic names);
        False if ``timeout_s`` passes first."""
        return node_module._wait_until(
            lambda: all(self.message_counts.get(topic, 0) >= n for topic, n in counts.items()), timeout_s)

    def close(self) -> None:
        """Stop recording, finish the MCAP file (its summary and indexes), write ``metadata.yaml`` for a
        bag directory. Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True  # listeners still running write nothing from here on
        for channel in self._channels:
            if channel.subscription is not None:
                channel.subscription.close()
        with self._lock:
            self._writer.add_metadata("rosbag2", {"ROS_DISTRO": str(self._node.distro)})
            self._writer.finish()
            self._stream.close()
            if self.directory is not None:
                (self.directory / "metadata.yaml").write_text(self._metadata_yaml(), encoding="utf-8")

    # the listener thread's side

    def _subscribe(self, channel: _Channel) -> None:
        def on_data_available(reader: DataReader) -> None:
            self._take(channel, reader)

        node = self._node
        reader = DataReader(node._participant, node._topic(channel.topic, channel.msg_type),
                            qos=node._endpoint_qos(channel.profile, channel.msg_type),
                            listener=Listener(on_data_available=on_data_available))
        channel.reader = reader
        channel.subscription = node._remember(node_module.Subscription(node, channel.topic, channel.msg_type, reader))

    def _take(self, channel: _Channel, reader: DataReader) -> None:
        while True:
            samples = ddspy_take(reader._ref, _TAKE_MASK, 64)
            if isinstance(samples, int) or not samples:
                return
            received_ns = time.time_ns()
            with self._lock:
                if self._closed:
                    return
                for data, info in samples:
                    if info.valid_data:  # not the notice of a writer that left
                        self._write(channel, reader, bytes(data), received_ns, info.source_timestamp)

    def _write(self, channel: _Channel, reader: DataReader, data: bytes, received_ns: int, source_ns: int) -> None:
        if channel.channel_id is None:
            channel.channel_id = self._register(channel, reader)
        stamp_ns = channel.stamp_of(data)
        publish_ns = stamp_ns if stamp_ns is not None else max(source_ns, 0)
        self._writer.add_message(channel.channel_id, log_time=received_ns, data=data, publish_time=publish_ns,
                                 sequence=channel.count)
        channel.count += 1
        self._first_ns = received_ns if self._first_ns is None else min(self._first_ns, received_ns)
        self._last_ns = max(self._last_ns, received_ns)

    def _register(self, channel: _Channel, reader: DataReader) -> int:
        """The channel of a topic, made when its first sample comes, so that the writers it came from
        are known: rosbag2 likewise records the QoS its publishers offer."""
        name = ros_type_name(channel.msg_type)
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(
                name=name, encoding="ros2msg", data=message_definition(channel.msg_type).encode("utf-8"))
        offered = []
        for handle in reader.get_matched_publications():
            endpoint = reader.get_matched_publication_data(handle)
            if endpoint is not None:
                offered.append(_profile_of(endpoint.qos, channel.profile))
        channel.offered = tuple(offered) or (channel.profile,)
        return self._writer.register_channel(
            topic=channel.topic, message_encoding="cdr", schema_id=self._schemas[name],
            metadata={"offered_qos_profiles": offered_qos_yaml(channel.offered),
                      "topic_type_hash": type_hash(channel.msg_type)})

    def _metadata_yaml(self) -> str:
        """rosbag2's ``metadata.yaml`` (version 8) of the bag directory."""
        start = self._first_ns or 0
        duration = self._last_ns - start if self._first_ns is not None else 0
        total = sum(c.count for c in self._channels)
        name = self.mcap_path.name
        lines = ["rosbag2_bagfile_information:", f"  version: {METADATA_VERSION}", "  storage_identifier: mcap",
                 "  duration:", f"    nanoseconds: {duration}", "  starting_time:",
                 f"    nanoseconds_since_epoch: {start}", f"  message_count: {total}", "  topics_with_message_count:"]
        for c in self._channels:
            if c.channel_id is None:
                continue
            lines += ["    - topic_metadata:", f"        name: {_quoted(c.topic)}",
                      f"        type: {ros_type_name(c.msg_type)}", "        serialization_format: cdr",
                      f"        offered_qos_profiles: {_quoted(offered_qos_yaml(c.offered))}",
                      f"        type_description_hash: {type_hash(c.msg_type)}", f"      message_count: {c.count}"]
        lines += ["  compression_format: \"\"", "  compression_mode: \"\"", "  relative_file_paths:",
                  f"    - {name}", "  files:", f"    - path: {name}", "      starting_time:",
                  f"        nanoseconds_since_epoch: {start}", "      duration:", f"        nanoseconds: {duration}",
                  f"      message_count: {total}", "  custom_data: ~", f"  ros_distro: {self._node.distro}"]
        return "\n".join(lines) + "\n"


def _quoted(text: str) -> str:
    """A YAML double-quoted scalar (JSON's string syntax is YAML's)."""
    return json.dumps(text)


def _stamp_reader(msg_type: type[IdlStruct]) -> Callable[[bytes], int | None]:
    """A function of a sample's CDR bytes to its ``header.stamp`` in ns (None without a header).

    A ``std_msgs/Header`` that opens a message is its first 8 bytes after the encapsulation header:
    ``int32 sec``, ``uint32 nanosec`` in the byte order the encapsulation names (``00 01``: little endian).
    """
    hints = list(field_hints(msg_type).values())
    if not hints or hints[0] is not Header:
        return lambda data: None

    def stamp(data: bytes) -> int | None:
        if len(data) < 12:
            return None
        order = "<" if data[1] & 1 else ">"
        sec, nanosec = struct.unpack_from(order + "iI", data, 4)
        ns = sec * 1_000_000_000 + nanosec
        return ns if ns >= 0 else None

    return stamp
