"""The catalog's message types hold the fields of ROS 2's own ``.msg`` files, in order, with their
constants; the Humble twins hold Humble's."""

from __future__ import annotations

import pytest
from ros_msg_files import HUMBLE_MSG_FILES, MSG_FILES, parse

from bimnav.rosmsg import catalog
from bimnav.rosmsg.definitions import MessageType

TYPES = {name: value for name, value in vars(catalog).items() if isinstance(value, MessageType)}


def described(msg_type: MessageType) -> tuple[list[str], list[tuple[str, str, str]]]:
    return list(msg_type.constants), [
        (f.name, f.type if isinstance(f.type, str) else f.type.short_name, f.shape) for f in msg_type.fields]


@pytest.mark.parametrize("constant", sorted(TYPES))
def test_each_type_has_the_fields_and_constants_of_its_msg_file(constant):
    msg_type = TYPES[constant]
    files = HUMBLE_MSG_FILES if constant.endswith("_HUMBLE") and msg_type.name in HUMBLE_MSG_FILES else MSG_FILES
    assert described(msg_type) == parse(msg_type.name, files[msg_type.name])


def test_every_msg_file_of_the_list_is_in_the_catalog_and_named_after_it():
    assert {t.name for t in TYPES.values()} == set(MSG_FILES)
    for constant, msg_type in TYPES.items():
        words = [w for w in constant.removesuffix("_HUMBLE").split("_")]
        assert "".join(w.title() for w in words).lower() == msg_type.name.split("/")[-1].lower(), constant


def test_only_range_and_the_gid_types_have_humble_twins_and_they_differ_where_humble_does():
    twins = {c.removesuffix("_HUMBLE") for c in TYPES if c.endswith("_HUMBLE")}
    assert twins == {"RANGE", "GID", "NODE_ENTITIES_INFO", "PARTICIPANT_ENTITIES_INFO"}
    assert [f.name for f in catalog.RANGE.fields] == [f.name for f in catalog.RANGE_HUMBLE.fields] + ["variance"]
    assert (catalog.GID.fields[0].shape, catalog.GID_HUMBLE.fields[0].shape) == ("[16]", "[24]")
    humble_participant = catalog.PARTICIPANT_ENTITIES_INFO_HUMBLE
    assert humble_participant.fields[0].type is catalog.GID_HUMBLE
    assert humble_participant.fields[1].type.fields[2].type is catalog.GID_HUMBLE
