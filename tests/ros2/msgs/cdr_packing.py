"""CDR as ROS 2 puts it on the wire, written here from the rules (shared/ROS2.md; OMG's XCDR1): the
encapsulation header ``00 01 00 00`` (little endian), then each value aligned to its own size (doubles
to 8) counted from the byte after the header; a string is its uint32 length with the NUL, its bytes and
the NUL; a sequence its uint32 count and its elements; a fixed array its elements alone."""

from __future__ import annotations

import struct


class Cdr:
    def __init__(self) -> None:
        self.body = bytearray()

    def _put(self, fmt: str, *values: object) -> Cdr:
        size = struct.calcsize(fmt[-1])
        self.body += bytes(-len(self.body) % size)
        self.body += struct.pack("<" + fmt, *values)
        return self

    def int8(self, *v: int) -> Cdr:
        return self._put(f"{len(v)}b", *v) if v else self

    def uint8(self, *v: int) -> Cdr:
        return self._put(f"{len(v)}B", *v) if v else self

    def int32(self, v: int) -> Cdr:
        return self._put("i", v)

    def uint32(self, v: int) -> Cdr:
        return self._put("I", v)

    def float32(self, *v: float) -> Cdr:
        return self._put(f"{len(v)}f", *v) if v else self

    def float64(self, *v: float) -> Cdr:
        return self._put(f"{len(v)}d", *v) if v else self

    def string(self, text: str) -> Cdr:
        data = text.encode("ascii") + b"\0"
        self.uint32(len(data))
        self.body += data
        return self

    def header(self, sec: int, nanosec: int, frame_id: str) -> Cdr:
        return self.int32(sec).uint32(nanosec).string(frame_id)

    def bytes(self) -> bytes:
        return b"\x00\x01\x00\x00" + bytes(self.body)
