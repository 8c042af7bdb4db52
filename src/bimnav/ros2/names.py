"""ROS 2 names on DDS: node names, namespaces, topic names and the domain id (the REP 105 frames are
:mod:`bimnav.rosmsg.frames`).

The rules are those of rmw and rcl (ros2/rmw ``validate_node_name.c``, ``validate_namespace.c``,
``validate_full_topic_name.c``; ros2/rcl ``validate_topic_name.c``, ``node.c``, ``domain_id.c``) and the
mapping of the design article "Topic and Service name mapping to DDS" (ros2/design,
``articles/140_topic_and_service_name_mapping.md``): a topic ``/ns/cmd_vel`` is the DDS topic
``rt/ns/cmd_vel``, a service ``/ns/srv`` the request topic ``rq/ns/srvRequest`` and the reply topic
``rr/ns/srvReply``.

>>> topic_name("cmd_vel", namespace="/robot")
'/robot/cmd_vel'
>>> dds_topic_name(topic_name("/tf", namespace="/robot"))  # an absolute name ignores the namespace
'rt/tf'
>>> topic_name("~/status", namespace="robot", node="bimnav")  # a node's private topic
'/robot/bimnav/status'

Type hashes (REP 2011): from Iron on, rmw_cyclonedds writes ``typehash=RIHS01_…;`` into each reader's
and writer's USER_DATA (ros2/rmw_cyclonedds, ``rmw_cyclonedds_cpp/src/rmw_node.cpp``,
``create_readwrite_qos``: lines 2247–2257 on rolling, 2250–2260 on jazzy) and reads it back from
discovered endpoints only to store it in the graph cache (``handle_builtintopic_endpoint``: lines
926–952 on rolling, 929–955 on jazzy); a hash it cannot parse is logged and replaced by zeros. Matching is
Cyclone's own, on topic name, DDS type name and QoS: rmw_cyclonedds's sertype carries no XTypes type
information (``serdata.cpp``, ``create_sertype``, line 692 on jazzy) and compares two types of one name by their type
support identifier only (``sertype_rmw_equal``, line 559). So a peer without a hash (Humble) still
exchanges data; bimnav publishes the hash anyway (:mod:`bimnav.ros2.msgs.type_hash`), so that
``ros2 topic info --verbose`` shows it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

from bimnav.errors import BimnavError

DOMAIN_ID_ENV = "ROS_DOMAIN_ID"
# DDSI port mapping (base 7400, domain gain 250, offsets up to 11): the highest domain whose ports fit in 16 bits.
MAX_DOMAIN_ID = 232
TOPIC_PREFIX = "rt"
REQUEST_PREFIX, REPLY_PREFIX = "rq", "rr"
MAX_TOPIC_LENGTH = 255 - 8  # RMW_TOPIC_MAX_NAME_LENGTH: DDS's 255, less room for the prefixes
MAX_NAMESPACE_LENGTH = MAX_TOPIC_LENGTH - 2
MAX_NODE_NAME_LENGTH = 255

class Ros2NameError(BimnavError):
    """A node name, namespace or topic name that ROS 2 would refuse."""


class DomainIdError(BimnavError):
    """A ROS 2 domain id (``ROS_DOMAIN_ID`` or an argument) that is not a number in 0..232."""


def node_name(name: str) -> str:
    """``name`` if it is a valid node name (letters, digits and ``_``, not starting with a digit)."""
    _check(name, "node name", bool(name), "must not be empty", 0)
    bad = next((i for i, c in enumerate(name) if not _alnum_or_underscore(c)), None)
    _check(name, "node name", bad is None, "must contain only letters, digits and '_'", bad)
    _check(name, "node name", not name[0].isdigit(), "must not start with a digit", 0)
    _check(name, "node name", len(name) <= MAX_NODE_NAME_LENGTH, f"must not exceed {MAX_NODE_NAME_LENGTH} characters",
           MAX_NODE_NAME_LENGTH)
    return name


def absolute_namespace(value: str) -> str:
    """The absolute namespace ``value`` stands for, as rcl makes it: ``""`` is ``/``, ``robot`` is ``/robot``.

    >>> absolute_namespace(""), absolute_namespace("robot"), absolute_namespace("/a/b")
    ('/', '/robot', '/a/b')
    >>> absolute_namespace("robot one")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    bimnav.ros2.names.Ros2NameError: namespace 'robot one' (read as '/robot one') must contain only letters, ... at character 6
    """
    absolute = value if value.startswith("/") else "/" + value
    if absolute != "/":
        _check_full_name(value, absolute, "namespace", MAX_NAMESPACE_LENGTH, "(unless it is just '/')")
    return absolute


def topic_name(name: str, *, namespace: str = "/", node: str | None = None) -> str:
    """The fully qualified name of topic ``name`` for a node ``node`` in ``namespace``: a relative name is
    joined to the namespace, and ``~`` stands for the node's own namespace (``/ns/node``). rcl's
    substitutions (``{node}``, ``{ns}``) are refused: bimnav's topic names are written out.

    >>> topic_name("scan", namespace="jackal")
    '/jackal/scan'
    >>> topic_name("2d/scan")
    Traceback (most recent call last):
    ...
    bimnav.ros2.names.Ros2NameError: topic name '2d/scan' must not have a part that starts with a digit, at character 0
    """
    _check_relative_name(name)
    if "{" in name:
        raise Ros2NameError(f"topic name {name!r}: bimnav does not expand substitutions such as {{node}}; "
                            "write the name out")
    root = absolute_namespace(namespace).rstrip("/")
    if name.startswith("~"):
        if node is None:
            raise Ros2NameError(f"topic name {name!r} starts with '~' (the node's namespace), but no node is given")
        full = f"{root}/{node_name(node)}{name[1:]}"
    else:
        full = name if name.startswith("/") else f"{root}/{name}"
    _check_full_name(name, full, "topic name", MAX_TOPIC_LENGTH)
    return full


def dds_topic_name(full_name: str) -> str:
    """The DDS topic of ROS 2 topic ``full_name`` (fully qualified): ``/ns/scan`` → ``rt/ns/scan``."""
    _check_full_name(full_name, full_name, "topic name", MAX_TOPIC_LENGTH)
    return TOPIC_PREFIX + full_name


def ros_topic_name(dds_name: str) -> str | None:
    """The ROS 2 topic a DDS topic carries (``rt/ns/scan`` → ``/ns/scan``); None for DDS topics that are no
    ROS topic (services' ``rq/``/``rr/``, ``ros_discovery_info``, DDS's own ``DCPS…``)."""
    prefix = TOPIC_PREFIX + "/"
    return dds_name[len(TOPIC_PREFIX):] if dds_name.startswith(prefix) else None


def dds_service_topic_names(full_name: str) -> tuple[str, str]:
    """The DDS request and reply topics of service ``full_name``: ``/ns/srv`` → ``(rq/ns/srvRequest, rr/ns/srvReply)``."""
    _check_full_name(full_name, full_name, "service name", MAX_TOPIC_LENGTH)
    return f"{REQUEST_PREFIX}{full_name}Request", f"{REPLY_PREFIX}{full_name}Reply"


def domain_id(value: int | str | None = None, *, environ: Mapping[str, str] = os.environ) -> int:
    """The ROS 2 domain id: ``value`` if given, else ``ROS_DOMAIN_ID`` from ``environ``, else 0 (also when
    the variable is empty, as rcl reads it).

    >>> domain_id(environ={}), domain_id(environ={"ROS_DOMAIN_ID": "42"}), domain_id(7)
    (0, 42, 7)
    >>> domain_id(environ={"ROS_DOMAIN_ID": "robot1"})
    Traceback (most recent call last):
    ...
    bimnav.ros2.names.DomainIdError: ROS_DOMAIN_ID='robot1' is not a domain id: a whole number from 0 to 232 is
    """
    where = "domain id"
    if value is None:
        value = environ.get(DOMAIN_ID_ENV, "").strip()
        where = DOMAIN_ID_ENV
        if value == "":
            return 0
    if isinstance(value, bool) or not (isinstance(value, int) or (value.isascii() and value.isdigit())):
        raise DomainIdError(f"{where}={value!r} is not a domain id: a whole number from 0 to {MAX_DOMAIN_ID} is")
    number = int(value)
    if not 0 <= number <= MAX_DOMAIN_ID:
        raise DomainIdError(f"{where}={value!r} is out of range: DDS maps domains 0 to {MAX_DOMAIN_ID} to UDP ports "
                            "(0 to 101 leave Linux's ephemeral ports alone)")
    return number


def _alnum_or_underscore(c: str) -> bool:
    return c == "_" or (c.isascii() and c.isalnum())


def _check(name: str, what: str, ok: bool, rule: str, index: int | None, *, read_as: str | None = None) -> None:
    if not ok:
        shown = repr(name) if read_as in (None, name) else f"{name!r} (read as {read_as!r})"
        raise Ros2NameError(f"{what} {shown} {rule}, at character {index}")


def _check_relative_name(name: str) -> None:
    """rcl's checks of a topic name as written (relative, ``~``, substitutions allowed)."""
    what = "topic name"
    _check(name, what, bool(name), "must not be empty", 0)
    _check(name, what, not name[0].isdigit(), "must not have a part that starts with a digit", 0)
    _check(name, what, not name.endswith("/"), "must not end with '/'", len(name) - 1)
    opened: int | None = None
    for i, c in enumerate(name):
        if c == "{":
            _check(name, what, opened is None, "must not nest substitutions", i)
            opened = i
        elif c == "}":
            _check(name, what, opened is not None, "has a '}' without its '{'", i)
            opened = None
        elif opened is not None:
            _check(name, what, _alnum_or_underscore(c), "must hold only letters, digits and '_' in a substitution", i)
            _check(name, what, not (c.isdigit() and i == opened + 1), "must not start a substitution with a digit", i)
        else:
            _check(name, what, _alnum_or_underscore(c) or c in "/~", "must contain only letters, digits, '_', '/', "
                   "'~' and '{}'", i)
            _check(name, what, c != "~" or i == 0, "may hold '~' only as its first character", i)
    _check(name, what, opened is None, "has a '{' that is not closed", opened)
    digit = next((i + 1 for i, c in enumerate(name[:-1]) if c == "/" and name[i + 1].isdigit()), None)
    _check(name, what, digit is None, "must not have a part that starts with a digit", digit)
    _check(name, what, not (name.startswith("~") and len(name) > 1 and name[1] != "/"), "must follow '~' with '/'", 1)


def _check_full_name(name: str, full: str, what: str, max_length: int, root_note: str = "") -> None:
    """rmw's checks of a fully qualified name ``full`` (a topic, or a namespace other than ``/``), written by
    the user as ``name``; the character an error points at is counted in ``full``."""

    def check(ok: bool, rule: str, index: int | None) -> None:
        _check(name, what, ok, rule, index, read_as=full)

    check(bool(full), "must not be empty", 0)
    check(full.startswith("/"), "must be absolute (start with '/')", 0)
    check(not full.endswith("/"), f"must not end with '/' {root_note}".rstrip(), len(full) - 1)
    bad = next((i for i, c in enumerate(full) if not (_alnum_or_underscore(c) or c == "/")), None)
    check(bad is None, "must contain only letters, digits, '_' and '/'", bad)
    repeated = full.find("//")
    check(repeated < 0, "must not contain '//'", repeated + 1)
    digit = next((i + 1 for i, c in enumerate(full[:-1]) if c == "/" and full[i + 1].isdigit()), None)
    check(digit is None, "must not have a part that starts with a digit", digit)
    check(len(full) <= max_length, f"must not exceed {max_length} characters", max_length - 1)
