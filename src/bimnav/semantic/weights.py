"""The cost terms of the room planner (paper Eq. 1–2), one small function per term.

Every term is normalised to about 0–1 for a typical room or door, so that the operator's
weights compare like with like: a weight of 2 on ``material`` and 1 on ``distance`` means a
fully glazed room costs as much as two ordinary room-to-room moves.

A passage from room A to room B through door d costs::

    distance · travel(A → d → B) / typical travel
  + door     · door_term(operation, push | pull | none)   (connector_term(kind) to change storeys)
  + material · glazed share of B's outline
  + area     · area(B) / large-room area
  + scan_age · 0.5 ** (age of B's last scan / half-life)   (0 if never scanned)
  + hazard   · 1 if B is flagged as a construction zone

so a route's total is Eq. 2: the node weights (Eq. 1) of every room entered plus the edge weights
of every door passed, with the start room's node weight added once.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import cache

TERMS = ("distance", "door", "material", "area", "scan_age", "hazard")


@dataclass(frozen=True)
class WeightProfile:
    """The operator's weight on each term; 0 switches a term off.

    The default, ``balanced``: distance counts most, a glazed room costs as much as a room-to-room
    move, pulling a door open costs about a third of one, big rooms a little more than small ones,
    a room scanned a moment ago two moves (so a round trip comes back through rooms it has not
    scanned yet when the detour is modest), and a construction zone ten moves — besides being
    avoided outright whenever another route exists.
    """

    distance: float = 1.0
    door: float = 0.3
    material: float = 1.0
    area: float = 0.2
    scan_age: float = 2.0
    hazard: float = 10.0
    name: str = "balanced"

    def __post_init__(self) -> None:
        for term in TERMS:
            value = getattr(self, term)
            if not (value >= 0.0):
                raise ValueError(f"weight {term} must be a non-negative number, got {value!r}")

    def with_weight(self, term: str, value: float) -> WeightProfile:
        if term not in TERMS:
            raise KeyError(f"unknown weight {term!r}; the terms are {', '.join(TERMS)}")
        return replace(self, **{term: float(value)}, name="custom")

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name in TERMS}


DEFAULT_PROFILE = WeightProfile()

# Door costs by how the robot meets the panel. Pulling a swing door towards itself is the hard
# case for a wheeled robot (or its operator); pushing is easier; sliding and automatic doors
# are nearly free.
DOOR_COSTS = {"push": 0.4, "pull": 1.0, "none": 0.1, "double_acting": 0.4, "folding": 0.6, "unknown": 0.5,
              "opening": 0.0}  # an opening (open plan, a room separation line) has nothing to open
# Changing storeys, in the door term's units: calling a lift and waiting for it, a flight of stairs, a ramp
# (nearly a corridor), and an operator carrying the robot (a person called away from their work: it is
# taken only when allowed, and only when nothing the robot can do alone gets there).
CONNECTOR_COSTS = {"lift": 1.5, "stair": 1.0, "ramp": 0.3, "handover": 20.0}
SCAN_HALF_LIFE_S = 1800.0  # a scan half an hour old counts half as "recent"


def distance_term(travel_m: float, typical_travel_m: float) -> float:
    """Travel through a passage, in units of the map's typical passage (its median)."""
    return travel_m / typical_travel_m


@cache  # a pure function of two short strings, asked once per passage: a map of 100,000 rooms asks it 240,000 times
def door_term(operation: str, approach: str) -> float:
    """Cost of getting through a door: ``approach`` is 'push', 'pull' or 'none' (no swing)."""
    if operation == "OPENING":
        return DOOR_COSTS["opening"]
    if "DOUBLE_SWING" in operation or "DOUBLE_ACTING" in operation:
        return DOOR_COSTS["double_acting"]
    if "FOLDING" in operation:
        return DOOR_COSTS["folding"]
    if any(tag in operation for tag in ("SLIDING", "ROLLINGUP")):
        return DOOR_COSTS["none"]
    if approach in ("push", "pull"):
        return DOOR_COSTS[approach]
    return DOOR_COSTS["unknown"]


def connector_term(kind: str) -> float:
    """Cost of changing storeys by ``kind``: ``lift``, ``stair``, ``ramp`` or ``handover``."""
    return CONNECTOR_COSTS[kind]


def material_term(glazed_fraction: float) -> float:
    """Glass fools a lidar: the share of the room's outline that is glass (0–1)."""
    return max(0.0, min(1.0, glazed_fraction))


def area_term(area_m2: float, large_room_m2: float) -> float:
    """Room area against the map's large-room area (its 95th percentile), capped at 1."""
    return min(1.0, area_m2 / large_room_m2) if large_room_m2 > 0 else 0.0


def scan_age_term(seconds_since_scan: float | None, half_life_s: float = SCAN_HALF_LIFE_S) -> float:
    """1 for a room scanned just now, halving every ``half_life_s``; 0 for a room never scanned."""
    if seconds_since_scan is None:
        return 0.0
    return 0.5 ** (max(0.0, seconds_since_scan) / half_life_s)


def hazard_term(is_hazard: bool) -> float:
    return 1.0 if is_hazard else 0.0
