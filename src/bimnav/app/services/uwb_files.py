"""Reading UWB logs in the CSV layout of ``shared/uwb/*/ranges.csv`` and their anchor files.

``ranges.csv``: ``t, anchor_id, range_m, tag_x, tag_y, tag_z`` and optionally ``seq`` and
``tag_id``. Rows that are malformed — a missing field, a non-number, NaN, a negative range — are
counted and skipped; a file without the required columns is an error naming them.
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bimnav.errors import BimnavError

REQUIRED = ("t", "anchor_id", "range_m", "tag_x", "tag_y", "tag_z")


@dataclass
class RangeLog:
    """Samples grouped by (sequence, tag, anchor), each sorted by time."""

    groups: dict[tuple[str, str, str], tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)
    malformed_rows: int = 0
    rows: int = 0

    def anchors(self) -> list[str]:
        return sorted({anchor for _, _, anchor in self.groups})


def read_ranges(path: str | Path) -> RangeLog:
    path = Path(path)
    rows: dict[tuple[str, str, str], list[tuple[float, float, float, float, float]]] = defaultdict(list)
    log = RangeLog()
    with _open(path) as stream:
        reader = csv.DictReader(stream)
        missing = [c for c in REQUIRED if c not in (reader.fieldnames or [])]
        if missing:
            raise BimnavError(f"{path}: not a UWB range log: missing column(s) {', '.join(missing)} "
                              f"(expected {', '.join(REQUIRED)}[, seq, tag_id])")
        for row in reader:
            log.rows += 1
            try:
                t, r = float(row["t"]), float(row["range_m"])
                tag = (float(row["tag_x"]), float(row["tag_y"]), float(row["tag_z"]))
                anchor = (row["anchor_id"] or "").strip()
            except (TypeError, ValueError):
                log.malformed_rows += 1
                continue
            if not anchor or not all(math.isfinite(v) for v in (t, r, *tag)) or r < 0:
                log.malformed_rows += 1
                continue
            key = ((row.get("seq") or "").strip(), (row.get("tag_id") or "").strip(), anchor)
            rows[key].append((t, r, *tag))
    for key, samples in rows.items():
        data = np.array(sorted(samples))
        log.groups[key] = (data[:, 0], data[:, 2:5], data[:, 1])
    return log


def read_anchors(path: str | Path, *, z_only: bool = False) -> dict[str, tuple[float, ...]]:
    """``anchor_id → (x, y, z)``, or with ``z_only`` ``anchor_id → (z,)`` (reading only those columns)."""
    path = Path(path)
    wanted = ("anchor_id", "z") if z_only else ("anchor_id", "x", "y", "z")
    out = {}
    with _open(path) as stream:
        reader = csv.DictReader(stream)
        missing = [c for c in wanted if c not in (reader.fieldnames or [])]
        if missing:
            raise BimnavError(f"{path}: not an anchor file: missing column(s) {', '.join(missing)}")
        for number, row in enumerate(reader, start=2):
            anchor = (row.get("anchor_id") or "").strip()
            if not anchor:
                raise BimnavError(f"{path}, line {number}: anchor_id is empty")
            if anchor in out:
                raise BimnavError(f"{path}, line {number}: anchor {anchor!r} is listed twice")
            values = []
            for column in wanted[1:]:
                try:
                    value = float(row[column])
                except (TypeError, ValueError):
                    raise BimnavError(f"{path}, line {number}: {column} of anchor {anchor!r} is not a number: "
                                      f"{row[column]!r}") from None
                if not math.isfinite(value):
                    raise BimnavError(f"{path}, line {number}: {column} of anchor {anchor!r} is not a finite "
                                      f"number: {row[column]!r}")
                values.append(value)
            out[anchor] = tuple(values)
    if not out:
        raise BimnavError(f"{path}: the anchor file lists no anchors")
    return out


def _open(path: Path):
    if not path.exists():
        raise BimnavError(f"{path}: no such file")
    try:
        return path.open(newline="", encoding="utf-8")
    except OSError as exc:
        raise BimnavError(f"{path}: cannot be read ({exc.strerror})") from None
