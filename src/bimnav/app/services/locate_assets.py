"""``bimnav locate-assets`` and ``bimnav uwb-calibrate`` over recorded UWB logs."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from bimnav.app.services.uwb_files import RangeLog, read_anchors, read_ranges
from bimnav.errors import BimnavError
from bimnav.uwb import calibrate_bias, locate_streams


def locate_assets(ranges_csv: Path, *, anchors_z: dict[str, float] | None = None, anchor_height: float | None = None,
                  bias_m: float = 0.0) -> dict:
    """Every anchor (beacon) of a log, located from the tag's positions: the ``--json`` document.

    Per anchor: the position, the windows that held (``detections``) and those refused with their
    reasons (``windows_rejected``), the ranges used, gated (``ranges_gated``, with why) and weighted
    down, the range noise and residual, and the covariance; ``quality`` is ``whole log`` when no
    window of usable geometry held, so the data were poor. ``gated`` sums the refusals per reason."""
    log = read_ranges(ranges_csv)
    rejected: Counter = Counter()
    found = []
    for anchor in log.anchors():
        if anchors_z is not None:
            if anchor not in anchors_z:
                rejected["anchor height unknown"] += 1
                continue
            z = anchors_z[anchor]
        else:
            z = float(anchor_height)  # type: ignore[arg-type]  # one of the two is given (the CLI's group)
        # a window never spans two sequences or two tags: each (seq, tag) stream is gated and windowed
        # alone; the position is fitted over all of them
        streams = [(positions, ranges) for (_, _, name), (_, positions, ranges) in log.groups.items()
                   if name == anchor]
        mine: Counter = Counter()
        d = locate_streams(anchor, streams, anchor_z=z, bias_m=bias_m, rejected=mine)
        rejected.update(mine)
        if d is None:
            continue
        found.append({"id": anchor, "x": round(d.x_m, 4), "y": round(d.y_m, 4), "z": round(d.z_m, 4),
                      "detections": d.detections, "std_x": round(d.std_x_m, 4), "std_y": round(d.std_y_m, 4),
                      **d.report(), "gated": {k: v for k, v in sorted(mine.items()) if v}})
    return {"anchors": found, "rejected_windows": {k: v for k, v in sorted(rejected.items()) if v},
            "malformed_rows": log.malformed_rows, "rows": log.rows}


def record_assets(result: dict, building, *, site=None, write_ifc: Path | None = None,
                  detected_at: str = "") -> list[dict]:
    """Put located anchors in their rooms: into the site state and/or a copy of the IFC model."""
    from shapely.geometry import Point

    from bimnav.building import Asset

    placed = []
    assets = []
    for a in result["anchors"]:
        space = next((s for s in building.spaces if s.footprint.contains(Point(a["x"], a["y"]))), None)
        placed.append(a | {"room": space.label if space else None, "space": space.id if space else None})
        assets.append(Asset(a["id"], f"Beacon {a['id']}", space.storey if space else
                            (building.storeys[0].id if building.storeys else None), space.id if space else None,
                            (a["x"], a["y"], a["z"]), (a["std_x"], a["std_y"]), a["detections"], detected_at))
        if site is not None:
            site.record_asset(a["id"], a["x"], a["y"], a["z"], std_x_m=a["std_x"], std_y_m=a["std_y"],
                              space_id=space.id if space else None, detections=a["detections"])
    if write_ifc is not None:
        from bimnav.ifc.assets import write_assets

        write_assets(building.source, write_ifc, assets)
    return placed


def calibrate(ranges_csv: Path, anchors_csv: Path, use: list[str]) -> dict:
    """The tag's constant range bias, from the ranges to beacons at known positions."""
    log: RangeLog = read_ranges(ranges_csv)
    anchors = read_anchors(anchors_csv)
    unknown = [a for a in use if a not in anchors]
    if unknown:
        raise BimnavError(f"{anchors_csv}: no anchor {', '.join(map(repr, unknown))}")
    positions, ranges, truth = [], [], []
    for (_, _, anchor), (_, p, r) in log.groups.items():
        if anchor in use:
            positions.append(p)
            ranges.append(r)
            truth.append(np.tile(anchors[anchor], (len(r), 1)))
    if not positions:
        raise BimnavError(f"{ranges_csv}: no ranges to {', '.join(use)}")
    bias = calibrate_bias(np.vstack(positions), np.concatenate(ranges), np.vstack(truth))
    return {"bias_m": round(bias, 4), "anchors": list(use), "samples": int(sum(len(r) for r in ranges))}
