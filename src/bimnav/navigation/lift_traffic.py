"""Lifts in a fleet's traffic, on the floors of several storeys: each lift's car is a resource for one
robot, reserved in the traffic schedule as a passage is (:mod:`bimnav.navigation.traffic`).

Each storey has its own passage labels (kept apart: no two storeys share a label), and on each storey
a lift reaches, its **landing** (the floor within ``landing_m`` of where a robot waits for the car and
steps off it) is a passage of its own. A robot whose leg ends at a lift claims, all at once, the
passages before it, the landing and the **car**; at the landing it takes the landing on the storey it
rides to as well (the car waits until that is clear), keeps the car and that landing through the ride
and gives them back once it is out of the landing upstairs (the reservation covers the ride and the
exits). A robot that finds the car taken stands before its claim,
off the landing, as before a passage another holds, and the wait is a wait on the car's holder in
the fleet's wait-for graph.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from bimnav.building import Building
from bimnav.grid import GridFrame, OccupancyGrid
from bimnav.navigation.cascade import MetricPath
from bimnav.navigation.mission import MissionRuntime
from bimnav.navigation.mission_state import MissionState
from bimnav.navigation.traffic import Claim


@dataclass
class Floors:
    """The passage labels of each storey the fleet drives on (``labels[storey]``, on ``frames[storey]``),
    with each lift's landings among them, and the key each lift's car has in the reservations."""

    labels: dict[str, np.ndarray]
    frames: dict[str, GridFrame]
    cars: dict[str, int] = field(default_factory=dict)  # lift id → its car's key (negative: no floor's label)
    landings: dict[tuple[str, str], int] = field(default_factory=dict)  # (lift id, storey) → its landing's label
    names: dict[int, str] = field(default_factory=dict)  # a car's key → the lift's label, for the operator
    landing_m: float = 1.0

    @classmethod
    def of(cls, building: Building, grids: Mapping[str, OccupancyGrid], labels: Mapping[str, np.ndarray],
           landing_m: float = 1.0) -> Floors:
        """The floors of ``grids`` (storey → grid) with their passage ``labels``: each storey's labels
        moved clear of the others' (the first storey's array kept as it is), and each lift's landing
        on each of them drawn in as a passage of its own (over the free floor within ``landing_m``)."""
        floors = cls({}, {}, landing_m=landing_m)
        top = 0
        for storey, grid in grids.items():
            own = labels[storey]
            if top:
                own = np.where(own > 0, own + top, 0)
            floors.labels[storey], floors.frames[storey] = own, grid.frame
            top = max(top, int(own.max(initial=0)))
        lifts = [c for c in building.vertical_connections if c.kind == "lift"]
        for i, lift in enumerate(lifts):
            floors.cars[lift.id] = -(i + 1)
            floors.names[-(i + 1)] = lift.label
            for landing in lift.landings:
                if landing.storey not in grids:
                    continue
                top += 1
                floors.landings[(lift.id, landing.storey)] = top
                _draw_disc(floors.labels[landing.storey], grids[landing.storey], landing.point, landing_m, top)
        return floors

    def passage_at(self, storey: str | None, x_m: float, y_m: float) -> int:
        """The passage label at ``(x_m, y_m)`` on ``storey`` (0: none, or a storey the fleet does not drive)."""
        labels, frame = self.labels.get(storey or ""), self.frames.get(storey or "")
        if labels is None or frame is None:
            return 0
        r, c = frame.to_cell(x_m, y_m)
        return int(labels[r, c]) if 0 <= r < frame.rows and 0 <= c < frame.cols else 0

    def riding(self, runtime: MissionRuntime) -> set[int]:
        """What ``runtime``'s robot holds while it changes storeys by a lift, from when it stands at the
        landing: the car and the landing it rides to (nothing otherwise)."""
        change = runtime.storey_change.change_ahead if runtime.state == MissionState.CHANGING_STOREY else None
        if change is None or change.connector not in self.cars:
            return set()
        return {self.cars[change.connector], self.landings.get((change.connector, change.to_storey), 0)} - {0}

    def lift_claims(self, runtime: MissionRuntime, path: MetricPath, claims: list[Claim]) -> list[Claim]:
        """``claims`` of ``runtime``'s ``path`` with the lifts in them: the claim ending at a lift's landing
        (the leg ends there) takes the car too; the claim leaving the landing a lift has set the robot
        down on takes the car, until the robot is out. (The landing it rides to it takes at the lift:
        :meth:`riding`.)"""
        driver = runtime.storey_change
        points = path.points
        ahead = driver.change_ahead
        if (ahead is not None and ahead.connector in self.cars and len(points)
                and np.hypot(*(points[-1] - np.asarray(ahead.start_xy))) <= self.landing_m):
            claims = _with(claims, len(points) - 1, {self.cars[ahead.connector]})
        behind = driver.legs[driver.leg - 1].change if 0 < driver.leg <= len(driver.legs) else None
        if (behind is not None and behind.connector in self.cars and len(points)
                and np.hypot(*(points[0] - np.asarray(behind.end_xy))) <= self.landing_m):
            claims = _with(claims, 0, {self.cars[behind.connector]})
        return claims

    def waiting_for(self, wanted: Iterable[int], blockers: Iterable[str]) -> str:
        """What a robot held before ``wanted`` waits for, for the operator."""
        names = ", ".join(sorted(blockers))
        lifts = sorted(self.names[k] for k in wanted if k in self.names)
        if lifts:
            return f"waiting for lift {', '.join(lifts)}: {names} has it"
        return f"waiting for {names} to clear the passage ahead"


def _with(claims: list[Claim], index: int, extra: set[int]) -> list[Claim]:
    """``claims`` with ``extra`` added to the one covering path index ``index`` (a claim of its own if none)."""
    if not any(c.start <= index <= c.end for c in claims):
        return sorted(claims + [Claim(index, index, frozenset(extra))], key=lambda c: c.start)
    return [Claim(c.start, c.end, c.passages | extra) if c.start <= index <= c.end else c for c in claims]


def _draw_disc(labels: np.ndarray, grid: OccupancyGrid, xy: tuple[float, float], radius_m: float, label: int) -> None:
    """Set ``label`` on the free cells of ``grid`` within ``radius_m`` of ``xy``."""
    frame = grid.frame
    r0, c0 = frame.to_cell(*xy)
    reach = int(np.ceil(radius_m / frame.resolution_m))
    rows = np.arange(max(r0 - reach, 0), min(r0 + reach + 1, frame.rows))
    cols = np.arange(max(c0 - reach, 0), min(c0 + reach + 1, frame.cols))
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    near = np.hypot(rr - r0, cc - c0) * frame.resolution_m <= radius_m
    near &= ~grid.occupied[rr, cc]
    labels[rr[near], cc[near]] = label
