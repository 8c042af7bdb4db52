"""An as-built deviation: where the site, as the robot saw it, differs from its model in a way the model's
keepers must hear of. The value kept in the site state; :mod:`bimnav.navigation.deviation_finder` finds them."""

from __future__ import annotations

import json
from dataclasses import dataclass

WALL_NOT_BUILT = "wall_not_built"  # a BIM wall the lidar sees through, from where it had a clear view of it
EXTRA_PARTITION = "extra_partition"  # a wall-like element where the BIM has free floor
DOOR_CLOSED = "door_closed"  # returns across a door's opening
DOOR_BLOCKED = "door_blocked"  # something stands before the door: the robot cannot pass it
KINDS = (WALL_NOT_BUILT, EXTRA_PARTITION, DOOR_CLOSED, DOOR_BLOCKED)
DOOR_KINDS = (DOOR_CLOSED, DOOR_BLOCKED)
TITLES = {WALL_NOT_BUILT: "Wall not built", EXTRA_PARTITION: "Partition not in the model",
          DOOR_CLOSED: "Door found closed", DOOR_BLOCKED: "Door found blocked"}


@dataclass(frozen=True)
class Deviation:
    """One deviation. ``element`` is the IFC GlobalId of the model's element concerned (the wall, the
    door; None for a partition the model lacks); ``global_ids`` every GlobalId it concerns, the element
    first, then the spaces it stands in or between (and, for a partition, the walls it abuts).
    ``footprint_wkt`` is where it is (world metres), ``confidence`` in [0, 1] (see
    :mod:`bimnav.navigation.deviation_finder`), ``evidence`` what the robot saw: ``points`` (world x, y),
    ``scans``, and per kind ``poses`` (x, y, yaw of the robot), ``beams_through``/``beams_returned``/
    ``bins_absent``/``bins_judged`` (a wall), or ``elements`` (the newly seen elements it rests on) and
    ``robot_poses`` (how many distinct robot poses saw them).

    >>> d = Deviation("door_blocked:D", DOOR_BLOCKED, "S", "D", ("D",), "POINT (1 2)", 1.0, 2.0, 0.9,
    ...               {"scans": 3}, 0.0, 5.0, "D04 blocked")
    >>> Deviation.from_row(d.to_row()) == d
    True
    >>> Deviation.from_dict(d.to_dict()) == d
    True
    """

    id: str
    kind: str
    storey: str | None
    element: str | None
    global_ids: tuple[str, ...]
    footprint_wkt: str
    x_m: float
    y_m: float
    confidence: float
    evidence: dict
    first_s: float
    last_s: float
    summary: str

    @property
    def title(self) -> str:
        return TITLES[self.kind]

    @property
    def pose_count(self) -> int:
        """How many distinct robot poses the evidence comes from."""
        poses = self.evidence.get("poses")
        return len(poses) if isinstance(poses, list) else int(self.evidence.get("robot_poses", 0))

    def to_row(self) -> tuple:
        return (self.id, self.kind, self.storey, self.element, json.dumps(list(self.global_ids)), self.footprint_wkt,
                self.x_m, self.y_m, self.confidence, json.dumps(self.evidence), self.first_s, self.last_s,
                self.summary)

    @classmethod
    def from_row(cls, row) -> Deviation:
        (id_, kind, storey, element, ids, footprint, x, y, confidence, evidence, first_s, last_s, summary) = row
        return cls(id_, kind, storey, element, tuple(json.loads(ids)), footprint, float(x), float(y),
                   float(confidence), json.loads(evidence), float(first_s), float(last_s), summary)

    @classmethod
    def from_dict(cls, item: dict) -> Deviation:
        """The deviation of :meth:`to_dict`'s JSON (a survey run's record keeps them so); its point rounded
        to the millimetre."""
        return cls(item["id"], item["kind"], item["storey"], item["element"], tuple(item["global_ids"]),
                   item["footprint_wkt"], float(item["x"]), float(item["y"]), float(item["confidence"]),
                   item["evidence"], float(item["first_s"]), float(item["last_s"]), item["summary"])

    def to_dict(self) -> dict:
        """Plain JSON (for the API and ``--json``)."""
        return {"id": self.id, "kind": self.kind, "title": self.title, "storey": self.storey, "element": self.element,
                "global_ids": list(self.global_ids), "x": round(self.x_m, 3), "y": round(self.y_m, 3),
                "confidence": round(self.confidence, 3), "footprint_wkt": self.footprint_wkt,
                "summary": self.summary, "first_s": self.first_s, "last_s": self.last_s, "evidence": self.evidence}
