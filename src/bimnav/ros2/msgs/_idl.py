"""Field types of the message modules, named once so that both Cyclone DDS and mypy can read them.

At run time ``types.array[T, n]`` and ``types.sequence[T]`` are ``Annotated[Sequence[T], marker]``, from
which Cyclone builds its serializer; mypy reads ``array`` and ``sequence`` as plain classes (cyclonedds
ships a mypy plugin for them, which bimnav's mypy configuration does not load), so it is shown the
``Sequence[T]`` the marker wraps.

The message modules do not use ``from __future__ import annotations``: Cyclone resolves a field's type
from its annotation, and cannot resolve one kept as a string such as ``"types.array[types.float64, 36]"``.
"""

import typing
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from cyclonedds.idl import IdlStruct, types
from cyclonedds.idl.types import array, sequence

if TYPE_CHECKING:
    Float64Array9 = Sequence[float]
    Float64Array36 = Sequence[float]
    Uint8Array16 = bytes  # Cyclone reads and writes a fixed-size uint8 array as bytes
    Uint8Array24 = bytes
    Float32Sequence = Sequence[float]
    Int8Sequence = Sequence[int]
    Uint8Sequence = Sequence[int]
    String256 = str
else:
    Float64Array9 = types.array[types.float64, 9]
    Float64Array36 = types.array[types.float64, 36]
    Uint8Array16 = types.array[types.uint8, 16]
    Uint8Array24 = types.array[types.uint8, 24]
    Float32Sequence = types.sequence[types.float32]
    Int8Sequence = types.sequence[types.int8]
    Uint8Sequence = types.sequence[types.uint8]
    String256 = types.bounded_str[256]


def zeros(n: int) -> "list[float]":
    """A fresh list of ``n`` zeros: the default of a fixed-size float array (a covariance)."""
    return [0.0] * n


def field_hints(msg_type: "type[IdlStruct]") -> "dict[str, Any]":
    """The fields of a message class and their annotated types, in declaration order."""
    return typing.get_type_hints(msg_type, include_extras=True)


def marker(hint: Any) -> Any:
    """Cyclone's annotation on a field type (``'float64'``, ``array[...]``, ``bounded_str[...]``) or None."""
    if typing.get_origin(hint) is typing.Annotated:
        return typing.get_args(hint)[1]
    return None


def element(hint: Any) -> Any:
    """The element type of an array or sequence field, the field's own type otherwise."""
    found = marker(hint)
    return found.subtype if isinstance(found, (array, sequence)) else hint
