"""A message's bytes as ROS 2 puts them on the wire and in MCAP: CDR (XCDR1, little endian), after its
4-byte encapsulation header.

:func:`encoder` compiles a :class:`~bimnav.rosmsg.definitions.MessageType` once into a function of a
message's value: a dict of field names to values or an object with those attributes (the dataclasses of
:mod:`bimnav.rosmsg.values`), nested messages alike, sequences and arrays as lists or NumPy arrays (a
primitive sequence goes out as one block of its array's bytes, which is what makes a scan's ranges or a
map's cells cheap). The rules are the OMG's CDR as the rmw implementations write it: each primitive
aligned to its size (at most 8) counted from the end of the encapsulation header; a string as a uint32
length with its terminating NUL, then its UTF-8 bytes and the NUL; a sequence as a uint32 count, then its
elements; a fixed array as its elements alone.

>>> from bimnav.rosmsg import catalog
>>> encode = encoder(catalog.TIME)
>>> encode({"sec": 3, "nanosec": 500}).hex(" ")
'00 01 00 00 03 00 00 00 f4 01 00 00'
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Callable
from typing import Any

import numpy as np

from bimnav.rosmsg.definitions import Field, MessageType

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
# (struct format, NumPy dtype) of each primitive but string; char is uint8 in ROS 2
_PRIMITIVES = {"bool": ("?", "?"), "byte": ("B", "u1"), "char": ("B", "u1"), "int8": ("b", "i1"),
               "uint8": ("B", "u1"), "int16": ("h", "<i2"), "uint16": ("H", "<u2"), "int32": ("i", "<i4"),
               "uint32": ("I", "<u4"), "int64": ("q", "<i8"), "uint64": ("Q", "<u8"), "float32": ("f", "<f4"),
               "float64": ("d", "<f8")}
_COUNT = struct.Struct("<I")

Encode = Callable[[bytearray, Any], None]


@functools.cache
def encoder(msg_type: MessageType) -> Callable[[Any], bytes]:
    """The function that writes a value of ``msg_type`` as its CDR bytes, encapsulation header first."""
    body = _message(msg_type)

    def encode(value: Any) -> bytes:
        out = bytearray(ENCAPSULATION)
        body(out, value)
        return bytes(out)

    return encode


def _align(out: bytearray, size: int) -> None:
    if pad := -(len(out) - len(ENCAPSULATION)) % size:
        out.extend(bytes(pad))


@functools.cache
def _message(msg_type: MessageType) -> Encode:
    fields = [(f.name, _field(f)) for f in msg_type.fields]

    def write(out: bytearray, value: Any) -> None:
        if isinstance(value, dict):
            for name, field in fields:
                field(out, value[name])
        else:
            for name, field in fields:
                field(out, getattr(value, name))

    return write


def _field(field: Field) -> Encode:
    one = _one(field.type)
    if not field.shape:
        return one
    counted = field.shape == "[]" or field.shape.startswith("[<=")
    if isinstance(field.type, str) and field.type in _PRIMITIVES:
        return _block(_PRIMITIVES[field.type][1], counted)

    def write(out: bytearray, values: Any) -> None:
        if counted:
            _align(out, 4)
            out.extend(_COUNT.pack(len(values)))
        for value in values:
            one(out, value)

    return write


def _one(kind: str | MessageType) -> Encode:
    if isinstance(kind, MessageType):
        return _message(kind)
    if kind not in _PRIMITIVES:  # string, string<=N
        return _string
    packer = struct.Struct("<" + _PRIMITIVES[kind][0])
    size = packer.size

    def write(out: bytearray, value: Any) -> None:
        _align(out, size)
        out.extend(packer.pack(value))

    return write


def _string(out: bytearray, value: str) -> None:
    data = value.encode() + b"\x00"
    _align(out, 4)
    out.extend(_COUNT.pack(len(data)))
    out.extend(data)


def _block(dtype: str, counted: bool) -> Encode:
    """A sequence or array of one primitive: its count (a sequence's), then its elements' bytes at once."""
    size = np.dtype(dtype).itemsize

    def write(out: bytearray, values: Any) -> None:
        data = np.ascontiguousarray(values, dtype=dtype)
        if counted:
            _align(out, 4)
            out.extend(_COUNT.pack(data.size))
        if data.size:
            _align(out, size)
            out.extend(data.tobytes())

    return write
