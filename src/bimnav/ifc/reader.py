"""``load_building``: an IFC file in, a :class:`bimnav.building.Building` out.

The reading runs in steps, each in a module of its own: the geometry pass (:mod:`bimnav.ifc.prisms`),
the storeys and obstacles (:mod:`bimnav.ifc.elements`), the spaces (:mod:`bimnav.ifc.spaces`), the
stairs, ramps and lifts (:mod:`bimnav.ifc.verticals`) and the ways through (:mod:`bimnav.ifc.doorways`),
sharing one :class:`bimnav.ifc.context.ReadContext`.
"""

from __future__ import annotations

import hashlib
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import ifcopenshell
from tqdm import tqdm

from bimnav.building.model import Building
from bimnav.ifc import cache as building_cache
from bimnav.ifc import relations
from bimnav.ifc.assets import read_assets
from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.doorways import read_doors, read_openings, read_wall_openings, wall_holes
from bimnav.ifc.elements import CurtainPart, curtain_parts, read_columns, read_storeys, read_walls, read_windows
from bimnav.ifc.prisms import read_prisms
from bimnav.ifc.scenario import read_scenario
from bimnav.ifc.schedule import read_schedule
from bimnav.ifc.schedule_csv import schedule_csv_path
from bimnav.ifc.source import open_ifc
from bimnav.ifc.spaces import bounded_spaces, derived_spaces, read_spaces
from bimnav.ifc.verticals import landed, read_verticals, vertical_elements, vertical_parts


def load_building(
    path: str | Path, *, use_space_boundaries: bool = True, progress: bool | None = None,
    derive_rooms: bool | None = None, cache: bool = True,
) -> Building:
    """Read an IFC2X3 or IFC4 file into a :class:`Building` (metres, world coordinates).

    Door–space links come from the model's IfcRelSpaceBoundary where it has them (unless
    ``use_space_boundaries`` is False), else from geometry: both sides of the door, across its
    host wall, are probed against the space footprints of its storey. What the model lacks is
    reported in ``Building.warnings``; only an unreadable file raises (:class:`IfcFileError`).
    ``progress`` shows a progress bar on stderr for imports longer than a second and a half
    (None: only when stderr is a terminal). ``derive_rooms`` finds rooms from the walls and doors
    (:mod:`bimnav.building.derived_rooms`): None, on the storeys that have no IfcSpace (in a model
    that has some elsewhere, only those with doors: not a foundation or a roof); True, on
    every storey, in place of the model's spaces; False, never.

    The model's construction schedule (its IfcWorkSchedule, or ``DESIGN.schedule.csv`` beside
    ``DESIGN.ifc``) is ``Building.schedule`` (:mod:`bimnav.ifc.schedule`).

    A model read before, unchanged, opens from bimnav's cache (:mod:`bimnav.ifc.cache`: the file's
    content, the options and bimnav's code decide) unless ``cache`` is False.
    """
    beside = schedule_csv_path(Path(path))  # a schedule beside the model is part of what is read
    schedule_key = hashlib.blake2b(beside.read_bytes(), digest_size=20).hexdigest() if beside.is_file() else None
    entry = building_cache.entry(Path(path), (use_space_boundaries, derive_rooms, schedule_key)) if cache else None
    unreadable: list[str] = []
    if entry is not None and (kept := building_cache.load(entry, Path(path), unreadable)) is not None:
        return kept
    context = ReadContext(open_ifc(path), Path(path), use_space_boundaries=use_space_boundaries,
                          derive_rooms=derive_rooms, progress=progress)
    building, named_by_file = read_model(context)
    if entry is not None:
        building_cache.store(entry, building, named_by_file=named_by_file)
    return replace(building, warnings=(*unreadable, *building.warnings)) if unreadable else building


@dataclass(frozen=True)
class _Elements:
    """The model's elements of each kind that the building is read from."""

    spaces: Entities
    doors: Entities
    walls: Entities
    parts: list[CurtainPart]
    columns: Entities
    windows: Entities
    verticals: Entities
    holes: list[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]]

    @classmethod
    def of(cls, ifc_file: ifcopenshell.file) -> _Elements:
        return cls(ifc_file.by_type("IfcSpace"), ifc_file.by_type("IfcDoor"), ifc_file.by_type("IfcWall"),
                   curtain_parts(ifc_file), ifc_file.by_type("IfcColumn"), ifc_file.by_type("IfcWindow"),
                   vertical_elements(ifc_file), wall_holes(ifc_file))

    def products(self) -> list[ifcopenshell.entity_instance]:
        """Every product whose plan is read (the stairs' and ramps' parts aside)."""
        return [*self.spaces, *self.walls, *(p for p, _, _ in self.parts), *self.columns, *self.windows,
                *self.verticals, *self.doors, *(hole for hole, _ in self.holes)]


def read_model(context: ReadContext) -> tuple[Building, bool]:
    """The building of the context's file, and whether it is named by the file (the model names none)."""
    found = _Elements.of(context.file)
    products = found.products()
    bar = tqdm(
        total=len(products), desc=f"Reading {context.path.name}", unit="element", delay=1.5,
        disable=(not sys.stderr.isatty()) if context.progress is None else not context.progress,
        file=sys.stderr, leave=False,
    )
    with bar:
        parts = [part for vertical in found.verticals for part in vertical_parts(vertical)]
        read_prisms(context, [*products, *parts], doors=found.doors, windows=found.windows, on_shape=bar.update)
    name, named_by_file = _building_name(context)
    building = _building(context, found, name)
    scenario = read_scenario(context.file, context.notes)
    if scenario is not None:  # by GlobalId, as the demo stores it; a room the model lacks is dropped
        scenario, dropped = scenario.resolved(lambda room: building.space(room).id)
        context.notes += dropped
    schedule = read_schedule(context.file, context.path, context.notes)
    return replace(building, scenario=scenario, schedule=schedule, warnings=context.warnings()), named_by_file


def _building(context: ReadContext, found: _Elements, name: str) -> Building:
    """The building ``name`` read from the elements once their prisms are known."""
    storeys = read_storeys(context)
    spaces = read_spaces(context, found.spaces)
    walls = read_walls(context, found.walls, found.parts)
    windows = read_windows(context, found.windows)
    columns = read_columns(context, found.columns)
    verticals = read_verticals(context, found.verticals)
    if context.derive is not False:
        spaces = derived_spaces(context, spaces, storeys, [*walls, *columns, *windows], found.doors)
    spaces = bounded_spaces(spaces, walls, windows)
    walls_by_id = {w.id: w for w in walls}
    doors = read_doors(context, found.doors, spaces, walls_by_id)
    openings = (read_wall_openings(context, found.holes, spaces, walls_by_id, storeys)
                + read_openings(context, spaces, [*walls, *columns, *windows, *verticals], storeys))
    assets = read_assets(context.file, relations.storey_of, {s.id for s in spaces})
    connections = landed(context, verticals, storeys, spaces)
    if not spaces:
        context.notes.append(
            "the model has no IfcSpace and no rooms could be derived from its walls and doors, so room "
            f"routes are not possible (walls are still read: {len(walls)})"
        )
    return Building(
        name=name, schema=context.file.schema, source=str(context.path), storeys=tuple(storeys),
        spaces=tuple(spaces), doors=tuple(doors), walls=tuple(walls), windows=tuple(windows),
        columns=tuple(columns), vertical_connections=tuple(connections), assets=tuple(assets),
        openings=tuple(openings),
    )


def _building_name(context: ReadContext) -> tuple[str, bool]:
    """The name of the model's building (else its project's), and False; else the file's, and True."""
    for cls in ("IfcBuilding", "IfcProject"):
        for entity in context.file.by_type(cls):
            if entity.Name:
                return str(entity.Name), False
    return context.path.stem, True
