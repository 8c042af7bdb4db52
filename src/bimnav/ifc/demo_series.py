"""The demo floor surveyed again and again: a series of site states, one IFC file a survey run, and the
changes known between consecutive runs (``bimnav demo-building DESIGN.ifc --as-built-series DIR``).

Each state is the demo floor as built on the evening of a run (:class:`SiteState`): the partition between
BUREAU 202 and 203 not built until some run, then put up; the partition across HALL CENTRAL built from
some run on; pallets stacked against door D04 from some run, cleared at a later one (or not within the
series); two pallet stacks moved between spots in the corridors and the hall (the second delivered at
some run; a spot a stack left stays empty that run). A seed draws at which runs these happen; the same
seed writes the same files. Every element keeps its GlobalId in every file where it exists (GlobalIds
come from element names, :func:`bimnav.ifc.demo.demo_guid`); the pallets are the files' scenario boxes.

``truth.json`` holds, for each run *k* ≥ 2, the changes since run *k* − 1 in the vocabulary of
``bimnav changes --json`` (:mod:`bimnav.app.services.changes`): ``kind`` (a deviation's kind or
``new_element``), ``status`` (``new`` or ``resolved``), ``element`` (the model element's GlobalId: the
wall not built, the door blocked; None for what the model lacks), ``footprint_wkt`` (where, world
metres) and ``room`` (the GlobalId of the room it stands in, None on a wall between two). A partition
built is an ``extra_partition`` and a ``new_element`` (what the lidar sees that the model lacks); pallets
against a door are a ``door_blocked`` and a ``new_element``; pallets moved are a ``new_element``
resolved where they stood and one new where they stand. With ``unchanged`` every run has the first
run's state and the truth has no change.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry

from bimnav.building import demo as layout
from bimnav.building.scenario import Box
from bimnav.errors import BimnavError
from bimnav.ifc.demo import demo_guid, write_demo_state

NOT_BUILT = layout.AS_BUILT_NOT_BUILT  # the wall put up at some run
PARTITION = layout.AS_BUILT_EXTRA_WALLS[0]  # the partition built at some run
BLOCKED_DOOR = layout.AS_BUILT_BLOCKED_DOOR
DOOR_PALLETS = layout.AS_BUILT_BOXES[0]  # the pallets stacked against it
MOVE_CHANCE = 0.4  # each run, the chance that a pallet stack on site is moved to another spot
TRUTH = "truth.json"


@dataclass(frozen=True)
class SiteState:
    """The floor on one run's evening: ``stacks`` the spot (an index of
    :data:`bimnav.building.demo.SERIES_PALLET_SPOTS`) of each pallet stack of
    :data:`~bimnav.building.demo.SERIES_STACKS` on site (None: not there)."""

    wall_built: bool
    partition: bool
    door_blocked: bool
    stacks: tuple[int | None, ...]

    @property
    def walls(self) -> tuple[layout.DemoWall, ...]:
        walls = tuple(w for w in layout.WALLS if self.wall_built or w.name != NOT_BUILT)
        return walls + ((PARTITION,) if self.partition else ())

    @property
    def boxes(self) -> tuple[Box, ...]:
        stacks = tuple(_stack(name, spot) for name, spot in zip(layout.SERIES_STACKS, self.stacks) if spot is not None)
        return layout.BOXES + ((DOOR_PALLETS,) if self.door_blocked else ()) + stacks


def site_states(runs: int, *, seed: int = 0, unchanged: bool = False) -> list[SiteState]:
    """The floor's state on each of ``runs`` runs (at least 2), drawn under ``seed``; with ``unchanged``,
    the first run's state every time."""
    if runs < 2:
        raise BimnavError(f"a series needs at least 2 runs to change between, got {runs}")
    rng = np.random.default_rng(seed)
    built_at, partition_at, blocked_at = (int(rng.integers(2, runs + 1)) for _ in range(3))
    cleared_at = int(rng.integers(blocked_at + 1, runs + 2))  # runs + 1: still blocked at the last run
    delivered_at = int(rng.integers(2, runs + 1))
    spots = len(layout.SERIES_PALLET_SPOTS)
    stacks: list[int | None] = [int(rng.integers(spots)), None]
    states = []
    for run in range(1, runs + 1):
        if run > 1:
            before = tuple(stacks)  # a spot a stack left this run stays empty until the next: one filled
            for i in range(len(stacks)):  # again by another stack the same day no survey could tell apart
                free = [s for s in range(spots) if s not in stacks and s not in before]
                if i == 1 and run == delivered_at:
                    stacks[i] = int(rng.choice(free))
                elif stacks[i] is not None and rng.random() < MOVE_CHANCE:
                    stacks[i] = int(rng.choice(free))
        states.append(SiteState(run >= built_at, run >= partition_at, blocked_at <= run < cleared_at, tuple(stacks)))
    return [states[0]] * runs if unchanged else states


def known_changes(before: SiteState, after: SiteState) -> list[dict]:
    """The changes from state ``before`` to state ``after``, as ``bimnav changes --json`` lists them."""
    out: list[dict] = []
    if before.wall_built != after.wall_built:
        wall = layout.wall(NOT_BUILT)
        out.append(_change("wall_not_built", not after.wall_built, demo_guid("IfcWall", wall.name), wall_footprint(wall)))
    if before.partition != after.partition:
        footprint = wall_footprint(PARTITION)
        out += [_change("extra_partition", after.partition, None, footprint),
                _change("new_element", after.partition, None, footprint)]
    if before.door_blocked != after.door_blocked:
        footprint = box_footprint(DOOR_PALLETS)
        out += [_change("door_blocked", after.door_blocked, demo_guid("IfcDoor", BLOCKED_DOOR), footprint),
                _change("new_element", after.door_blocked, None, footprint)]
    for name, was, now in zip(layout.SERIES_STACKS, before.stacks, after.stacks):
        if was == now:
            continue
        if was is not None:
            out.append(_change("new_element", False, None, box_footprint(_stack(name, was))))
        if now is not None:
            out.append(_change("new_element", True, None, box_footprint(_stack(name, now))))
    return out


def write_demo_series(out_dir: str | Path, *, runs: int = 5, seed: int = 0, unchanged: bool = False) -> Path:
    """Write ``out_dir``/run-01.ifc … (one a run, :func:`site_states`) and ``out_dir``/truth.json (the changes
    between consecutive runs, :func:`known_changes`); return the truth's path."""
    states = site_states(runs, seed=seed, unchanged=unchanged)
    out_dir = Path(out_dir)
    files = []
    for run, state in enumerate(states, start=1):
        name = f"run-{run:02d}.ifc"
        scenario = replace(layout.SCENARIO, name=f"bimnav demo (as built, run {run})", boxes=state.boxes)
        write_demo_state(out_dir / name, state.walls, scenario)
        files.append(name)
    truth = {"seed": seed, "runs": runs, "unchanged": unchanged, "files": files,
             "states": [asdict(s) for s in states],
             "changes": [{"since": k, "until": k + 1, "changes": known_changes(states[k - 1], states[k])}
                         for k in range(1, runs)]}
    path = out_dir / TRUTH
    path.write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")
    return path


def wall_footprint(wall: layout.DemoWall) -> BaseGeometry:
    """A wall's footprint as the demo's author writes it: its centre line run half an exterior wall's
    thickness past each end, as thick as the wall."""
    line = LineString([wall.start, wall.end])
    extend = layout.EXTERIOR_THICKNESS_M / 2.0
    (x0, y0), (x1, y1) = wall.start, wall.end
    ux, uy = (x1 - x0) / line.length, (y1 - y0) / line.length
    longer = LineString([(x0 - ux * extend, y0 - uy * extend), (x1 + ux * extend, y1 + uy * extend)])
    return longer.buffer(wall.thickness_m / 2.0, cap_style="flat")


def box_footprint(item: Box) -> BaseGeometry:
    (cx, cy), (sx, sy) = item.centre, item.size_m
    return box(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)


def _stack(name: str, spot: int) -> Box:
    return Box(name, layout.SERIES_PALLET_SPOTS[spot], layout.SERIES_PALLET_SIZE_M, layout.SERIES_PALLET_HEIGHT_M)


def _change(kind: str, new: bool, element: str | None, footprint: BaseGeometry) -> dict:
    return {"kind": kind, "status": "new" if new else "resolved", "element": element, "footprint_wkt": footprint.wkt,
            "room": _room(footprint.centroid)}


def _room(point: Point) -> str | None:
    """The GlobalId of the ground-floor room ``point`` lies inside (None on a boundary)."""
    room = next((r for r in layout.ROOMS if r.x0 < point.x < r.x1 and r.y0 < point.y < r.y1), None)
    return None if room is None else demo_guid("IfcSpace", room.number)
