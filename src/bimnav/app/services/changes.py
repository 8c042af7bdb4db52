"""What changed on the site between two survey runs: the runs' records (``Site.survey_runs``) compared.

Each record holds what the site state knew when its run ended: the deviations from the model, the
elements the robot saw that the model lacks, the assets located, and each room surveyed with the share
of its floor seen. Between run *since* and run *until*:

- a deviation or a new element is ``new`` when *until* has it and *since* had not, ``still`` when both
  have it, ``resolved`` when *since* had it and *until* has not (the wall built after all, the pallets
  gone). Two findings are the same when they have the same id; or when they are of one kind (a door
  found closed and found blocked are one: the door is unusable) and concern the same model element
  (the wall, the door); or, for what the model lacks (a partition, a new element), when they are of one
  kind on the same place (footprints within 0.3 m). A finding may be the same as several (the two faces
  of a box, seen as two elements on one run and one on the next): none of them is new or resolved;
- an asset ``moved`` (``new``) when its two positions lie further apart than their located uncertainty
  allows (twice the combined standard deviation, and at least 0.1 m);
- a room surveyed in *until* but not seen to its target is ``room_not_seen``: ``new`` when *since* saw
  it, ``still`` when it did not either; ``resolved`` when *since* did not see it and *until* saw it.

Each change of a deviation or a new element keeps ``source``, its finding's place in its run's list
(*until*'s, or *since*'s when resolved), for the history of findings over every run
(:mod:`bimnav.app.services.change_history`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

from shapely import wkt

from bimnav.errors import BimnavError
from bimnav.navigation.deviation_record import DOOR_KINDS

SAME_PLACE_M = 0.3  # two footprints this close are taken for the same finding
MOVE_SIGMAS = 2.0
MIN_MOVE_M = 0.1
# the lists of a run's record that hold findings, and the kind of each of their items
FINDING_KINDS: dict[str, Callable[[dict], str]] = {"deviations": lambda d: d["kind"],
                                                   "new_elements": lambda e: "new_element"}


@dataclass(frozen=True)
class Change:
    kind: str  # a deviation's kind, "new_element", "asset_moved" or "room_not_seen"
    status: str  # new, still or resolved
    element: str | None = None  # the model element's GlobalId (a deviation), or the new element's id
    footprint_wkt: str | None = None
    asset: str | None = None
    room: str | None = None  # the room's GlobalId
    evidence: dict = field(default_factory=dict)
    source: int | None = field(default=None, compare=False)  # the finding's index in its run's list

    def to_dict(self) -> dict:
        out = asdict(self)
        del out["source"]
        return out


def select_runs(runs: list[dict], since: int | None, until: int | None) -> tuple[dict, dict]:
    """The two runs to compare (by default the last two), by number."""
    by_number = {r["run"]: r for r in runs}
    if len(runs) < 2 and (since is None or until is None):
        raise BimnavError(f"comparing needs two survey runs; the site state has {len(runs)}")
    until = runs[-1]["run"] if until is None else until
    since = max((n for n in by_number if n < until), default=None) if since is None else since
    for name, number in (("--since", since), ("--until", until)):
        if number not in by_number:
            known = ", ".join(map(str, by_number)) or "none"
            raise BimnavError(f"{name}: no survey run {number} in the site state (its runs: {known})")
    assert since is not None and until is not None
    if since >= until:
        raise BimnavError(f"--since {since} is not before --until {until}")
    return by_number[since], by_number[until]


def compare(before: dict, after: dict) -> list[Change]:
    """The changes from record ``before`` to record ``after`` (each a run's ``record``)."""
    changes = _findings(before.get("deviations", []), after.get("deviations", []), "deviations",
                        lambda d: d.get("element"), lambda d: {"confidence": d.get("confidence"),
                                                               "summary": d.get("summary")})
    changes += _findings(before.get("new_elements", []), after.get("new_elements", []), "new_elements",
                         lambda e: e["id"], lambda e: {"area_m2": round(e.get("area_m2", 0.0), 2),
                                                       "scans": e.get("scans")})
    changes += assets_moved(before.get("assets", []), after.get("assets", []))
    changes += _rooms(before.get("rooms", []), after.get("rooms", []))
    return changes


def _findings(before: list[dict], after: list[dict], group: str, element, evidence) -> list[Change]:
    """Each finding of ``after`` still there when ``before`` has the same one, new when not; each of
    ``before`` that ``after`` does not have, resolved. One finding may match several (two faces of one box)."""
    kind = FINDING_KINDS[group]
    out = [Change(kind(item), "still" if any(same_finding(old, item, kind) for old in before) else "new",
                  element(item), item["footprint_wkt"], evidence=evidence(item), source=index)
           for index, item in enumerate(after)]
    out += [Change(kind(old), "resolved", element(old), old["footprint_wkt"], evidence=evidence(old), source=index)
            for index, old in enumerate(before) if not any(same_finding(old, item, kind) for item in after)]
    return out


def pair_findings(before: list[dict], after: list[dict], kind: Callable[[dict], str]) -> list[int | None]:
    """For each finding of ``after``, the index of the same one in ``before`` (:func:`same_finding`), or
    None: each of ``before`` is taken once, by the first of ``after`` it matches (a finding's history
    continues one thread)."""
    twins: list[int | None] = []
    for item in after:
        twin = next((i for i, old in enumerate(before) if i not in twins and same_finding(old, item, kind)), None)
        twins.append(twin)
    return twins


def same_finding(a: dict, b: dict, kind: Callable[[dict], str]) -> bool:
    """Whether findings ``a`` and ``b`` are the same one: the same id; or, of the same kind (a door found
    closed and found blocked being one), the deviation of the same model element, or what the model lacks on
    the same place (footprints within :data:`SAME_PLACE_M`)."""
    if a["id"] == b["id"]:
        return True
    if _family(kind(a)) != _family(kind(b)):
        return False
    if kind(a) != "new_element" and (a.get("element") is not None or b.get("element") is not None):
        return a.get("element") == b.get("element")  # a model element's deviation: the same element
    return bool(_shape(a["footprint_wkt"]).distance(_shape(b["footprint_wkt"])) <= SAME_PLACE_M)


def _family(kind: str) -> str:
    return "door" if kind in DOOR_KINDS else kind


@functools.lru_cache(maxsize=4096)
def _shape(footprint_wkt: str):
    """A footprint read once: the history of findings compares each with many, run after run."""
    return wkt.loads(footprint_wkt)


def assets_moved(before: list[dict], after: list[dict]) -> list[Change]:
    """The assets of ``after`` that lie further from where ``before`` had them than their uncertainty allows."""
    was = {a["id"]: a for a in before}
    out = []
    for asset in after:
        old = was.get(asset["id"])
        if old is None:
            continue
        moved = math.dist((old["x"], old["y"]), (asset["x"], asset["y"]))
        sigma = math.hypot(old.get("std_x") or 0.0, old.get("std_y") or 0.0,
                           asset.get("std_x") or 0.0, asset.get("std_y") or 0.0)
        if moved > max(MOVE_SIGMAS * sigma, MIN_MOVE_M):
            out.append(Change("asset_moved", "new", asset=asset["id"], room=asset.get("space"),
                              evidence={"from": [old["x"], old["y"]], "to": [asset["x"], asset["y"]],
                                        "moved_m": round(moved, 3), "uncertainty_m": round(MOVE_SIGMAS * sigma, 3)}))
    return out


def _rooms(before: list[dict], after: list[dict]) -> list[Change]:
    seen_before = {r["id"]: r["reached"] for r in before}
    out = []
    for room in after:
        if room["reached"] and seen_before.get(room["id"]) is not False:
            continue
        status = "resolved" if room["reached"] else "still" if seen_before.get(room["id"]) is False else "new"
        out.append(Change("room_not_seen", status, room=room["id"], evidence={
            "label": room["label"], "coverage": room["coverage"], "reason": room["reason"]}))
    return out
