"""ROS 2 names: the cases of rcl's and rmw's own tests (ros2/rcl test_expand_topic_name.cpp,
test_validate_topic_name.cpp; ros2/rmw test_validate_namespace.cpp, test_validate_node_name.cpp)."""

from __future__ import annotations

import re

import pytest

from bimnav.errors import BimnavError
from bimnav.ros2 import names
from bimnav.ros2.names import DomainIdError, Ros2NameError, absolute_namespace, domain_id, topic_name


@pytest.mark.parametrize(("name", "node", "namespace", "expected"), [
    ("/chatter", "my_node", "/my_ns", "/chatter"),
    ("chatter", "my_node", "/my_ns", "/my_ns/chatter"),
    ("ping", "my_node", "/", "/ping"),
    ("/ping", "my_node", "/", "/ping"),
    ("~", "my_node", "/", "/my_node"),
    ("~", "my_node", "/my_ns", "/my_ns/my_node"),
    ("~/ping", "my_node", "/", "/my_node/ping"),
    ("~/ping", "my_node", "/my_ns", "/my_ns/my_node/ping"),
])
def test_topic_names_expand_as_rcl_expands_them(name, node, namespace, expected):
    assert topic_name(name, namespace=namespace, node=node) == expected


@pytest.mark.parametrize(("name", "index"), [
    ("123abc", 0), ("123", 0), (" ", 0), ("foo bar", 3), ("/~", 1), ("~foo", 1), ("foo~", 3), ("foo~/bar", 3),
    ("foo/~bar", 4), ("foo/~/bar", 4), ("foo/", 3), ("", 0), ("foo/123bar", 4), ("foo/bar}/baz", 7),
    ("foo/{bar", 4), ("{$}", 1), ("{{bar}_baz}", 1), ("foo/{bar/baz}", 8), ("{1foo}", 1),
])
def test_topic_names_rcl_refuses_are_refused_at_the_same_character(name, index):
    with pytest.raises(Ros2NameError, match=rf"topic name {re.escape(repr(name))} .*, at character {index}$"):
        topic_name(name, node="my_node")


def test_substitutions_are_refused_with_a_clear_message():
    with pytest.raises(Ros2NameError, match="does not expand substitutions"):
        topic_name("{node}/chatter", node="my_node")


def test_a_private_topic_needs_a_node():
    with pytest.raises(Ros2NameError, match="no node is given"):
        topic_name("~/status")


@pytest.mark.parametrize(("value", "expected"), [
    ("", "/"), ("/", "/"), ("/basename_only", "/basename_only"), ("/with_one/heirarchy", "/with_one/heirarchy"),
    ("robot", "/robot"), ("not/absolute", "/not/absolute"),  # rcl's node.c prefixes the '/' before rmw checks
])
def test_namespaces_are_made_absolute_as_rcl_does(value, expected):
    assert absolute_namespace(value) == expected


@pytest.mark.parametrize(("value", "rule"), [
    ("/ends/with/", "must not end with '/'"), ("/~/unexpanded_tilde", "only letters"),
    ("/unexpanded_sub/{node}", "only letters"), ("/question?", "only letters"), ("/with spaces", "only letters"),
    ("/repeated//slashes", "must not contain '//'"), ("/9starts_with_number", "starts with a digit"),
    ("/starts/42with/number", "starts with a digit"), ("/" + "a" * names.MAX_NAMESPACE_LENGTH, "must not exceed 245"),
])
def test_bad_namespaces_are_refused_by_name_with_the_rule(value, rule):
    with pytest.raises(Ros2NameError, match=rf"^namespace {re.escape(repr(value))} .*{rule}") as raised:
        absolute_namespace(value)
    assert isinstance(raised.value, BimnavError)  # the CLI prints it as one line


def test_a_namespace_error_shows_how_the_name_was_read():
    with pytest.raises(Ros2NameError, match=r"namespace 'robot one' \(read as '/robot one'\) must contain only"):
        absolute_namespace("robot one")


@pytest.mark.parametrize("value", ["my_node", "_x", "a" * 255])
def test_good_node_names_pass(value):
    assert names.node_name(value) == value


@pytest.mark.parametrize(("value", "rule"), [
    ("", "must not be empty"), ("my-node", "only letters"), ("ns/node", "only letters"), ("1node", "start with a digit"),
    ("a" * 256, "must not exceed 255"), ("nöde", "only letters"),
])
def test_bad_node_names_are_refused(value, rule):
    with pytest.raises(Ros2NameError, match=rf"node name {re.escape(repr(value))} .*{rule}"):
        names.node_name(value)


def test_a_topic_in_a_namespace_maps_to_its_dds_topic():
    assert names.dds_topic_name(topic_name("cmd_vel", namespace="/t")) == "rt/t/cmd_vel"
    assert names.ros_topic_name("rt/t/cmd_vel") == "/t/cmd_vel"
    assert names.ros_topic_name("ros_discovery_info") is None
    assert names.ros_topic_name("rq/add_two_intsRequest") is None
    assert names.dds_service_topic_names("/add_two_ints") == ("rq/add_two_intsRequest", "rr/add_two_intsReply")


def test_only_fully_qualified_names_map_to_dds():
    with pytest.raises(Ros2NameError, match="must be absolute"):
        names.dds_topic_name("cmd_vel")


@pytest.mark.parametrize(("environ", "expected"), [
    ({}, 0), ({"ROS_DOMAIN_ID": ""}, 0), ({"ROS_DOMAIN_ID": " 42 "}, 42), ({"ROS_DOMAIN_ID": "232"}, 232),
])
def test_the_domain_id_comes_from_ros_domain_id_or_is_0(environ, expected):
    assert domain_id(environ=environ) == expected


@pytest.mark.parametrize(("value", "rule"), [
    ("robot1", "is not a domain id"), ("-1", "is not a domain id"), ("4.5", "is not a domain id"),
    ("233", "is out of range"), ("١", "is not a domain id"),
])
def test_a_bad_ros_domain_id_is_refused_naming_it(value, rule):
    with pytest.raises(DomainIdError, match=rf"ROS_DOMAIN_ID={value!r} {rule}"):
        domain_id(environ={"ROS_DOMAIN_ID": value})


def test_an_explicit_domain_id_wins_over_the_environment():
    assert domain_id(5, environ={"ROS_DOMAIN_ID": "9"}) == 5
    with pytest.raises(DomainIdError, match="domain id=300 is out of range"):
        domain_id(300)
    with pytest.raises(DomainIdError, match="is not a domain id"):
        domain_id(True)
