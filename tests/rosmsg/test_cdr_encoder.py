"""bimnav's CDR encoder against mcap_ros2's (the writer Foxglove's MCAP library ships, parsing the same
``.msg`` schema text): every message type of the catalog, with random values, sequences empty and not
(where the alignment after a count differs), byte for byte; and read back by mcap_ros2's decoder."""

from __future__ import annotations

import random

import numpy as np
import pytest
from mcap_ros2._dynamic import generate_dynamic, serialize_dynamic

from bimnav.rosmsg import catalog
from bimnav.rosmsg.cdr import encoder
from bimnav.rosmsg.definitions import MessageType, message_definition

TYPES = sorted({t.name: t for t in vars(catalog).values() if isinstance(t, MessageType)}.items())
# char is uint8 in ROS 2 (rosidl) and int8 to mcap_ros2: 0–127 are the same byte in both
INTS = {"byte": (0, 255), "char": (0, 127), "int8": (-128, 127), "uint8": (0, 255), "int16": (-2 ** 15, 2 ** 15 - 1),
        "uint16": (0, 2 ** 16 - 1), "int32": (-2 ** 31, 2 ** 31 - 1), "uint32": (0, 2 ** 32 - 1),
        "int64": (-2 ** 63, 2 ** 63 - 1), "uint64": (0, 2 ** 64 - 1)}


def _primitive(kind: str, rng: random.Random):
    if kind == "bool":
        return rng.random() < 0.5
    if kind in INTS:
        return rng.randint(*INTS[kind])
    if kind.startswith("string"):
        return "".join(rng.choice("abcé/_ 0") for _ in range(rng.randint(0, 7)))
    value = rng.uniform(-1e3, 1e3)
    return float(np.float32(value)) if kind == "float32" else value


def value_of(msg_type: MessageType, rng: random.Random, empty: bool) -> dict:
    """A random value of ``msg_type``; its sequences empty when ``empty``, else of 1–4 elements."""
    out = {}
    for field in msg_type.fields:
        def one(kind=field.type):
            return value_of(kind, rng, empty) if isinstance(kind, MessageType) else _primitive(kind, rng)
        if not field.shape:
            out[field.name] = one()
        elif field.shape.startswith("[") and field.shape[1:-1].isdigit():
            out[field.name] = [one() for _ in range(int(field.shape[1:-1]))]
        else:
            out[field.name] = [] if empty else [one() for _ in range(rng.randint(1, 4))]
    return out


def peer_value(msg_type: MessageType, value: dict) -> dict:
    """The same value as mcap_ros2's encoder takes it: byte and uint8 sequences as bytes."""
    out = dict(value)
    for field in msg_type.fields:
        if isinstance(field.type, MessageType):
            convert = lambda v, t=field.type: peer_value(t, v)  # noqa: E731
            out[field.name] = [convert(v) for v in value[field.name]] if field.shape else convert(value[field.name])
        elif field.shape and field.type in ("byte", "uint8"):
            out[field.name] = bytes(value[field.name])
    return out


@pytest.mark.parametrize(("name", "msg_type"), TYPES, ids=[name for name, _ in TYPES])
def test_every_catalog_type_encodes_as_mcap_ros2_does_and_reads_back(name, msg_type):
    peer = serialize_dynamic(msg_type.short_name, message_definition(msg_type))[msg_type.short_name]
    decode = generate_dynamic(msg_type.short_name, message_definition(msg_type))[msg_type.short_name]
    ours = encoder(msg_type)
    for seed in range(20):
        rng = random.Random(seed)
        value = value_of(msg_type, rng, empty=seed % 3 == 0)
        data = ours(value)
        assert data == bytes(peer(peer_value(msg_type, value))), (name, seed)
        assert decode(data) is not None


def test_a_primitive_sequence_goes_out_from_a_numpy_array_as_from_a_list():
    ranges = np.linspace(0.1, 30.0, 360)
    scan = {"header": {"stamp": {"sec": 1, "nanosec": 2}, "frame_id": "base_link"}, "angle_min": -3.14,
            "angle_max": 3.14, "angle_increment": 0.0175, "time_increment": 0.0, "scan_time": 0.1,
            "range_min": 0.1, "range_max": 30.0, "intensities": []}
    encode = encoder(catalog.LASER_SCAN)
    assert encode({**scan, "ranges": ranges}) == encode({**scan, "ranges": [float(r) for r in ranges]})
    decoded = generate_dynamic("sensor_msgs/LaserScan", message_definition(catalog.LASER_SCAN))[
        "sensor_msgs/LaserScan"](encode({**scan, "ranges": ranges}))
    assert np.allclose(decoded.ranges, ranges.astype(np.float32)) and decoded.header.frame_id == "base_link"
