"""A ROS 2 node without ROS: one Cyclone DDS participant, publishers and subscriptions on ROS 2 topics.

>>> from bimnav.ros2 import msgs, qos
>>> with Node("doc_talker", namespace="/doc", domain_id=231, discovery_info=False) as node:
...     cmd_vel = node.publisher("cmd_vel", msgs.Twist, qos.DEFAULT)
...     listener = node.subscription("cmd_vel", msgs.Twist, qos.DEFAULT)
...     cmd_vel.topic, cmd_vel.wait_for_subscriptions(1, timeout_s=5.0)
...     cmd_vel.publish(msgs.Twist(linear=msgs.Vector3(x=0.5)))
...     listener.wait_for_messages(timeout_s=5.0)[0].linear.x
('/doc/cmd_vel', True)
0.5

It speaks as rmw_cyclonedds does (ros2/rmw_cyclonedds, rmw_cyclonedds_cpp/src/rmw_node.cpp): the
participant's USER_DATA says ``enclave=/;``, each topic ``/ns/name`` is the DDS topic ``rt/ns/name`` of
the DDS type ``pkg::msg::dds_::Name_``, each reader and writer carries ``typehash=RIHS01_…;`` in its
USER_DATA (Iron and later), and the node announces itself and its endpoints on ``ros_discovery_info``
so that ``ros2 node list`` and ``ros2 topic info -v`` see it. Data flows without any of that: DDS
matches on topic name, type name and QoS.

Thread safety: ``publish``, ``take`` and the status queries may be called from any thread. A
subscription's callback runs on a Cyclone DDS listener thread, one message at a time; it must return
quickly and must not close the node.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from cyclonedds.core import Entity, Listener
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from bimnav.ros2 import names, qos
from bimnav.ros2.msgs import Distro, type_hash
from bimnav.ros2.msgs.rmw_dds_common import participant_entities_info
from bimnav.ros2.qos import QosProfile

M = TypeVar("M", bound=IdlStruct)
DISCOVERY_TOPIC = "ros_discovery_info"  # a DDS topic of its own, without the rt/ prefix
ENCLAVE = "/"
_POLL_S = 0.005


class Publisher(Generic[M]):
    """A DDS writer on one ROS 2 topic; made by :meth:`Node.publisher`."""

    def __init__(self, node: Node, topic: str, msg_type: type[M], writer: DataWriter) -> None:
        self.topic = topic
        self.msg_type = msg_type
        self.guid: bytes = writer.guid.bytes  # the writer's GUID, as rmw_cyclonedds copies it into a Gid
        self._node = node
        self._writer = writer

    def publish(self, msg: M) -> None:
        """Send ``msg`` to every matched subscription."""
        if not isinstance(msg, self.msg_type):
            raise TypeError(f"{self.topic} carries {self.msg_type.__name__}, not {type(msg).__name__}")
        self._writer.write(msg)

    @property
    def subscription_count(self) -> int:
        """How many readers (of any participant) this writer is matched with now."""
        return int(self._writer.get_publication_matched_status().current_count)

    def wait_for_subscriptions(self, count: int = 1, *, timeout_s: float) -> bool:
        """Wait until at least ``count`` readers are matched; False if ``timeout_s`` passes first."""
        return _wait_until(lambda: self.subscription_count >= count, timeout_s)

    def close(self) -> None:
        """Delete the writer: matched readers see it leave (it is no longer announced)."""
        self._node._forget(self)


class Subscription(Generic[M]):
    """A DDS reader on one ROS 2 topic; made by :meth:`Node.subscription`.

    Without a callback, received messages wait in the reader's history (the profile's depth, the
    oldest dropped first) until :meth:`take` returns them; with one, the callback takes them all.
    """

    def __init__(self, node: Node, topic: str, msg_type: type[M], reader: DataReader) -> None:
        self.topic = topic
        self.msg_type = msg_type
        self.guid: bytes = reader.guid.bytes
        self._node = node
        self._reader = reader

    def take(self) -> list[M]:
        """The messages received since the last ``take``, oldest first (each with Cyclone's
        ``sample_info``: ``source_timestamp`` in ns, ...)."""
        return _take(self._reader, self.msg_type)

    def wait_for_messages(self, *, timeout_s: float) -> list[M]:
        """:meth:`take`, waiting up to ``timeout_s`` for at least one message (an empty list if none came)."""
        deadline = time.monotonic() + timeout_s
        taken = self.take()
        while not taken and time.monotonic() < deadline:
            time.sleep(_POLL_S)
            taken = self.take()
        return taken

    @property
    def publisher_count(self) -> int:
        """How many writers (of any participant) this reader is matched with now."""
        return int(self._reader.get_subscription_matched_status().current_count)

    def wait_for_publishers(self, count: int = 1, *, timeout_s: float) -> bool:
        """Wait until at least ``count`` writers are matched; False if ``timeout_s`` passes first."""
        return _wait_until(lambda: self.publisher_count >= count, timeout_s)

    def close(self) -> None:
        self._node._forget(self)


class Node:
    """A ROS 2 node: ``name`` in ``namespace`` (``""`` is ``/``, ``robot`` is ``/robot``) on one DDS
    domain participant of domain ``domain_id`` (default: ``ROS_DOMAIN_ID``, else 0).

    ``distro`` picks the layout of the discovery messages (Humble's GIDs are 24 bytes, later ones 16)
    and whether endpoints advertise type hashes (Iron and later). ``discovery_info=False`` leaves out
    ``ros_discovery_info``: data still flows, ``ros2 node list`` just does not show the node.
    Use it as a context manager, or call :meth:`close`.
    """

    def __init__(self, name: str, namespace: str = "", *, domain_id: int | None = None,
                 distro: Distro | str = Distro.JAZZY, discovery_info: bool = True) -> None:
        self.name = names.node_name(name)
        self.namespace = names.absolute_namespace(namespace)
        self.domain_id = names.domain_id(domain_id)
        self.distro = Distro.parse(distro)
        self._lock = threading.Lock()
        self._topics: dict[str, Topic] = {}
        self._endpoints: list[Publisher[Any] | Subscription[Any]] = []
        self._participant = DomainParticipant(self.domain_id, qos=Qos(Policy.Userdata(data=f"enclave={ENCLAVE};".encode())))
        self.guid: bytes = self._participant.guid.bytes  # the node's gid in ros_discovery_info
        self._closed = False
        self._discovery: DataWriter | None = None
        if discovery_info:
            info_type = self.distro.participant_entities_info_type
            topic = Topic(self._participant, DISCOVERY_TOPIC, info_type, qos=qos.dds_qos(qos.DISCOVERY_INFO_WRITER))
            self._discovery = DataWriter(self._participant, topic, qos=self._endpoint_qos(qos.DISCOVERY_INFO_WRITER,
                                                                                            info_type))
            self._announce()

    def __enter__(self) -> Node:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def topic_name(self, topic: str) -> str:
        """The fully qualified name of ``topic`` for this node (relative names join its namespace)."""
        return names.topic_name(topic, namespace=self.namespace, node=self.name)

    def publisher(self, topic: str, msg_type: type[M], profile: QosProfile) -> Publisher[M]:
        """A writer of ``msg_type`` on ``topic`` (relative to the node's namespace) with QoS ``profile``."""
        full = self.topic_name(topic)
        writer = DataWriter(self._participant, self._topic(full, msg_type), qos=self._endpoint_qos(profile, msg_type))
        return self._remember(Publisher(self, full, msg_type, writer))

    def subscription(self, topic: str, msg_type: type[M], profile: QosProfile,
                     callback: Callable[[M], None] | None = None) -> Subscription[M]:
        """A reader of ``msg_type`` on ``topic`` with QoS ``profile``; with ``callback``, each message is
        handed to it as it arrives (on a DDS thread), otherwise :meth:`Subscription.take` returns them."""
        full = self.topic_name(topic)
        listener = None
        if callback is not None:
            def on_data_available(reader: DataReader | None) -> None:
                if reader is None:  # Cyclone found no reader for the call: it was deleted as data came
                    return
                for msg in _take(reader, msg_type):
                    callback(msg)

            listener = Listener(on_data_available=on_data_available)
        reader = DataReader(self._participant, self._topic(full, msg_type), qos=self._endpoint_qos(profile, msg_type),
                            listener=listener)
        return self._remember(Subscription(self, full, msg_type, reader))

    def close(self) -> None:
        """Delete the participant and everything in it; peers see the node leave. Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            entities = [_entity(e) for e in self._endpoints] + ([self._discovery] if self._discovery else [])
            entities += [*self._topics.values(), self._participant]
            self._endpoints.clear()
            self._topics.clear()
            self._discovery = None
        for entity in entities:
            _delete(entity)

    def _topic(self, full_name: str, msg_type: type[IdlStruct]) -> Topic:
        dds_name = names.dds_topic_name(full_name)
        with self._lock:
            self._check_open()
            topic = self._topics.get(dds_name)
            if topic is None:
                topic = self._topics[dds_name] = Topic(self._participant, dds_name, msg_type)
            elif topic.data_type is not msg_type:
                raise TypeError(f"{full_name} already carries {topic.data_type.__name__} in this node, "
                                f"not {msg_type.__name__}")
            return topic

    def _endpoint_qos(self, profile: QosProfile, msg_type: type[IdlStruct]) -> Qos:
        advertised = f"typehash={type_hash(msg_type)};" if self.distro.advertises_type_hashes else ""
        return qos.dds_qos(profile, user_data=advertised.encode("ascii"))

    def _remember(self, endpoint: Any) -> Any:
        with self._lock:
            self._check_open()
            self._endpoints.append(endpoint)
        self._announce()
        return endpoint

    def _forget(self, endpoint: Publisher[Any] | Subscription[Any]) -> None:
        with self._lock:
            if endpoint not in self._endpoints:
                return
            self._endpoints.remove(endpoint)
        _delete(_entity(endpoint))
        self._announce()

    def _announce(self) -> None:
        """Publish the node and its endpoints' GUIDs on ros_discovery_info (rmw_dds_common's graph)."""
        with self._lock:
            if self._discovery is None or self._closed:
                return
            info = participant_entities_info(
                self.guid, self.namespace, self.name, [e.guid for e in self._endpoints if isinstance(e, Subscription)],
                [e.guid for e in self._endpoints if isinstance(e, Publisher)], humble=self.distro is Distro.HUMBLE)
            self._discovery.write(info)

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError(f"node {self.name} is closed")


def _entity(endpoint: Publisher[Any] | Subscription[Any]) -> Entity:
    return endpoint._writer if isinstance(endpoint, Publisher) else endpoint._reader


def _delete(entity: Entity) -> None:
    """Delete a DDS entity now. The binding deletes an entity when its Python object is collected, in
    ``__del__``, which is idempotent; calling it is the only way to delete one at a known moment."""
    entity.__del__()


def _take(reader: DataReader, msg_type: type[M]) -> list[M]:
    samples = reader.take(N=256)
    taken = [s for s in samples if isinstance(s, msg_type)]  # not the invalid samples of a writer leaving
    while len(samples) == 256:
        samples = reader.take(N=256)
        taken += [s for s in samples if isinstance(s, msg_type)]
    return taken


def _wait_until(condition: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() >= deadline:
            return False
        time.sleep(_POLL_S)
    return True
