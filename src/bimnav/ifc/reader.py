"""Reading an IFC file into a :class:`bimnav.building.Building` (:func:`read_model`; what users call is
:func:`bimnav.ifc.load_building`, which opens a model read before from the cache).

The reading runs in steps, each in a module of its own: the geometry pass (:mod:`bimnav.ifc.prisms`),
the storeys and obstacles (:mod:`bimnav.ifc.elements`), the spaces (:mod:`bimnav.ifc.spaces`), the
stairs, ramps and lifts (:mod:`bimnav.ifc.verticals`) and the ways through (:mod:`bimnav.ifc.doorways`),
sharing one :class:`bimnav.ifc.context.ReadContext`.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, replace

import ifcopenshell
from tqdm import tqdm

from bimnav.building.model import Building
from bimnav.ifc.assets import read_assets
from bimnav.ifc.context import Entities, ReadContext
from bimnav.ifc.doorways import read_doors, read_openings, read_wall_openings, wall_holes
from bimnav.ifc.elements import CurtainPart, curtain_parts, read_columns, read_railings, read_storeys, read_walls, read_windows
from bimnav.ifc.prisms import read_prisms
from bimnav.ifc.scenario import read_scenario
from bimnav.ifc.schedule import read_schedule
from bimnav.ifc.spaces import bounded_spaces, derived_spaces, read_spaces
from bimnav.ifc.verticals import landed, read_verticals, vertical_elements, vertical_parts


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
    railings: Entities

    @classmethod
    def of(cls, context: ReadContext) -> _Elements:
        """The elements of the context's file (of its one storey, when it reads one)."""
        ifc_file, keeps = context.file, context.keeps

        def kept(kind: str) -> list[ifcopenshell.entity_instance]:
            return [e for e in ifc_file.by_type(kind) if keeps(e)]

        return cls(kept("IfcSpace"), kept("IfcDoor"), kept("IfcWall"),
                   [p for p in curtain_parts(ifc_file) if keeps(p[2])], kept("IfcColumn"), kept("IfcWindow"),
                   [e for e in vertical_elements(ifc_file) if keeps(e)],
                   [h for h in wall_holes(ifc_file) if keeps(h[1])], kept("IfcRailing"))

    def products(self) -> list[ifcopenshell.entity_instance]:
        """Every product whose plan is read (the stairs' and ramps' parts aside)."""
        return [*self.spaces, *self.walls, *(p for p, _, _ in self.parts), *self.columns, *self.windows,
                *self.verticals, *self.doors, *(hole for hole, _ in self.holes), *self.railings]


def read_model(context: ReadContext) -> tuple[Building, bool]:
    """The building of the context's file, and whether it is named by the file (the model names none)."""
    found = _Elements.of(context)
    products = found.products()
    of_storey = f", {context.storey.Name or context.storey.GlobalId}" if context.storey is not None else ""
    bar = tqdm(
        total=len(products), desc=f"Reading {context.path.name}{of_storey}", unit="element", delay=1.5,
        disable=(not sys.stderr.isatty()) if context.progress is None else not context.progress,
        file=sys.stderr, leave=False,
    )
    with bar:
        parts = [part for vertical in found.verticals for part in vertical_parts(vertical)]
        read_prisms(context, [*products, *parts], doors=found.doors, windows=found.windows,
                    on_shape=_progress(context, bar), keep=[hole for hole, _ in found.holes],
                    sloped=[*found.walls, *(p for p, _, _ in found.parts), *found.railings])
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
    walls = read_walls(context, found.walls, found.parts, found.holes)
    railings = read_railings(context, found.railings)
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
    assets = [a for a in read_assets(context.file, context.storeys.storey_of, {s.id for s in spaces})
              if context.storey is None or a.storey == context.storey.GlobalId]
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
        openings=tuple(openings), railings=tuple(railings),
    )


def _progress(context: ReadContext, bar: tqdm) -> Callable[[ifcopenshell.entity_instance], None]:
    """What the geometry pass calls for each product done: the bar moves on and names the product's storey."""
    shown: list[str | None] = [None]

    def done(product: ifcopenshell.entity_instance) -> None:
        bar.update()
        storey = context.storeys.storey_of(product)
        name = (storey.Name or storey.GlobalId) if storey is not None else None
        if name != shown[0] and name is not None and not bar.disable:
            shown[0] = name
            bar.set_postfix_str(name, refresh=False)

    return done


def _building_name(context: ReadContext) -> tuple[str, bool]:
    """The name of the model's building (else its project's), and False; else the file's, and True."""
    for cls in ("IfcBuilding", "IfcProject"):
        for entity in context.file.by_type(cls):
            if entity.Name:
                return str(entity.Name), False
    return context.path.stem, True
