"""The ``.msg`` text of message types: what rosbags (an independent ``.msg`` parser, with its own copies of
each distribution's files) reads out of it is each distribution's definition, and the layout of the
dependencies is rosbag2's (depth first, each once, sorted by name), checked on a hand-made type graph."""

from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bimnav.rosmsg import catalog
from bimnav.rosmsg.definitions import DELIMITER, Field, MessageType, dependencies, message_definition, msg_text

JAZZY, HUMBLE = get_typestore(Stores.ROS2_JAZZY), get_typestore(Stores.ROS2_HUMBLE)
TYPES = {name: value for name, value in vars(catalog).items() if isinstance(value, MessageType)}


@pytest.mark.parametrize("constant", sorted(TYPES))
def test_each_definition_parses_to_the_distribution_own_definitions(constant):
    msg_type = TYPES[constant]
    store = HUMBLE if constant.endswith("_HUMBLE") else JAZZY
    parsed = get_types_from_msg(message_definition(msg_type), msg_type.name)
    assert msg_type.name in parsed
    known = {name: definition for name, definition in parsed.items() if name in store.fielddefs}
    if msg_type.name.startswith("nav2_msgs/"):  # not in rosbags' stores: its dependencies are
        assert set(parsed) - set(known) == {msg_type.name}
    else:
        assert set(known) == set(parsed)
    for name, definition in known.items():
        assert definition == store.fielddefs[name], name


def test_dependencies_come_depth_first_each_once_in_sorted_order():
    leaf = MessageType("pkg/msg/Leaf", (Field("v", "uint8"),))
    other = MessageType("other_pkg/msg/Thing", (Field("leaf", leaf), Field("name", "string<=8")))
    middle = MessageType("pkg/msg/Middle", (Field("leaf", leaf, "[]"),))
    top = MessageType("pkg/msg/Top", (Field("z", other), Field("m", middle, "[3]"), Field("again", leaf)))
    expected = (
        "other_pkg/Thing z\nMiddle[3] m\nLeaf again\n"
        f"\n{DELIMITER}\nMSG: other_pkg/Thing\npkg/Leaf leaf\nstring<=8 name\n"
        f"\n{DELIMITER}\nMSG: pkg/Leaf\nuint8 v\n"
        f"\n{DELIMITER}\nMSG: pkg/Middle\nLeaf[] leaf\n")
    assert message_definition(top) == expected
    assert list(dependencies(top)) == ["other_pkg/Thing", "pkg/Middle", "pkg/Leaf"]


def test_constants_come_before_the_fields():
    assert msg_text(catalog.RANGE_HUMBLE).splitlines()[:3] == ["uint8 ULTRASOUND=0", "uint8 INFRARED=1",
                                                                 "std_msgs/Header header"]


@pytest.mark.parametrize(("make", "message"), [
    (lambda: Field("x", "float128"), "not a ROS 2 primitive"),
    (lambda: Field("x", "string<=0"), "not a ROS 2 primitive"),
    (lambda: Field("x", "float64", "[0]"), "not an array or sequence shape"),
    (lambda: Field("x", "float64", "[<=]"), "not an array or sequence shape"),
    (lambda: MessageType("geometry_msgs/Pose", ()), "not a ROS 2 message type name"),
])
def test_what_no_msg_file_could_say_is_refused(make, message):
    with pytest.raises(ValueError, match=message):
        make()
