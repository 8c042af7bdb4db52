"""``load_building``: an IFC file in, a :class:`bimnav.building.Building` out."""

from __future__ import annotations

import math
import sys
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path

import ifcopenshell
import ifcopenshell.util.element
import ifcopenshell.util.unit
from shapely import STRtree
from tqdm import tqdm

from bimnav.building.boundaries import Boundary, bounding_summary
from bimnav.building.connectors import land, stairwells
from bimnav.building.derived_rooms import derive_rooms
from bimnav.building.model import (
    Building,
    Column,
    Door,
    LinkSource,
    Space,
    Storey,
    VerticalConnection,
    Wall,
    WallKind,
    Window,
)
from bimnav.building.passages import OPENING, openings
from bimnav.geometry.polygons import union_footprints
from bimnav.ifc import cache as building_cache
from bimnav.ifc import relations
from bimnav.ifc.assets import read_assets
from bimnav.ifc.doors import DoorFrame, SpaceIndex, door_frame, probe_sides, seat_in_wall
from bimnav.ifc.scenario import read_scenario
from bimnav.ifc.shapes import Placements, Prism, extruded_prism, kernel_meshes, virtual_boundaries
from bimnav.ifc.source import open_ifc

_VERTICAL_CLASSES = {"IfcStair": "stair", "IfcRamp": "ramp", "IfcStairFlight": "stair", "IfcRampFlight": "ramp",
                     "IfcTransportElement": "lift"}
_TRANSPORT_KINDS = {"ELEVATOR": "lift", "ESCALATOR": "stair", "NOTDEFINED": "lift", "USERDEFINED": "lift", "": "lift"}
_NO_SWING = ("SLIDING", "ROLLINGUP", "REVOLVING", "FOLDING", "DOUBLE_SWING", "DOUBLE_DOOR_DOUBLE_SWING")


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

    A model read before, unchanged, opens from bimnav's cache (:mod:`bimnav.ifc.cache`: the file's
    content, the options and bimnav's code decide) unless ``cache`` is False.
    """
    entry = building_cache.entry(Path(path), (use_space_boundaries, derive_rooms)) if cache else None
    if entry is not None and (kept := building_cache.load(entry, Path(path))) is not None:
        return kept
    ifc_file = open_ifc(path)
    reader = _Reader(ifc_file, Path(path), use_space_boundaries, progress, derive_rooms)
    building = reader.read()
    if entry is not None:
        building_cache.store(entry, building, named_by_file=reader.named_by_file)
    return building


class _Reader:
    def __init__(self, ifc_file: ifcopenshell.file, path: Path, use_sb: bool, progress: bool | None,
                 derive: bool | None = None):
        self.file = ifc_file
        self.path = path
        self.named_by_file = False  # the model names no building nor project: the file's name is used
        self.use_sb = use_sb
        self.derive = derive
        self.progress = progress
        self.problems: dict[str, list[str]] = defaultdict(list)
        self.notes: list[str] = []
        self.scale = self._unit_scale()
        self.placements = Placements(self.scale)

    # -- orchestration ---------------------------------------------------------------------
    def read(self) -> Building:
        f = self.file
        spaces = f.by_type("IfcSpace")
        doors = f.by_type("IfcDoor")
        walls = f.by_type("IfcWall")
        parts = self._curtain_parts()
        columns = f.by_type("IfcColumn")
        windows = f.by_type("IfcWindow")
        verticals = [e for cls in _VERTICAL_CLASSES for e in f.by_type(cls) if _connection_kind(e) is not None]
        holes = self._holes()
        products = [*spaces, *walls, *(p for p, _, _ in parts), *columns, *windows, *verticals, *doors,
                    *(hole for hole, _ in holes)]

        bar = tqdm(
            total=len(products), desc=f"Reading {self.path.name}", unit="element", delay=1.5,
            disable=(not sys.stderr.isatty()) if self.progress is None else not self.progress,
            file=sys.stderr, leave=False,
        )
        with bar:
            self.prisms = self._shapes(products, doors, windows, verticals, bar)

        storeys = self._storeys()
        space_models = self._spaces(spaces)
        wall_models = self._walls(walls, parts)
        window_models = self._windows(windows)
        column_models = self._columns(columns)
        vertical_models = self._verticals(verticals)
        if self.derive is not False:
            space_models = self._derived(space_models, storeys, [*wall_models, *column_models, *window_models], doors)
        space_models = self._bounded(space_models, wall_models, window_models)
        walls_by_id = {w.id: w for w in wall_models}
        door_models = self._doors(doors, space_models, walls_by_id)
        obstacles = [*wall_models, *column_models, *window_models, *vertical_models]
        opening_models = (self._wall_openings(holes, space_models, walls_by_id, storeys)
                          + self._openings(space_models, obstacles, storeys))
        asset_models = read_assets(f, relations.storey_of, {s.id for s in space_models})
        connections = self._landed(vertical_models, storeys, space_models)

        if not space_models:
            self.notes.append(
                "the model has no IfcSpace and no rooms could be derived from its walls and doors, so room "
                f"routes are not possible (walls are still read: {len(wall_models)})"
            )
        building = Building(
            name=self._building_name(),
            schema=f.schema,
            source=str(self.path),
            storeys=tuple(storeys),
            spaces=tuple(space_models),
            doors=tuple(door_models),
            walls=tuple(wall_models),
            windows=tuple(window_models),
            columns=tuple(column_models),
            vertical_connections=tuple(connections),
            assets=tuple(asset_models),
            openings=tuple(opening_models),
        )
        scenario = read_scenario(f, self.notes)
        if scenario is not None:  # by GlobalId, as the demo stores it; a room the model lacks is dropped
            scenario, dropped = scenario.resolved(lambda room: building.space(room).id)
            self.notes += dropped
        return replace(building, scenario=scenario,
                       warnings=tuple(self.notes + [self._problem_line(k, v) for k, v in self.problems.items()]))

    # -- geometry ----------------------------------------------------------------------------
    def _shapes(self, products, doors, windows, verticals, bar) -> dict[int, Prism]:
        """Prisms of every product: the fast path first, the kernel for the rest."""
        prisms: dict[int, Prism] = {}
        for_kernel: list[ifcopenshell.entity_instance] = []
        kernel_only = {e.id() for e in doors}
        for vertical in verticals:
            products = [*products, *_vertical_parts(vertical)]
        for product in products:
            prism = None
            if product.id() not in kernel_only:
                prism = extruded_prism(product, self.placements)
                if prism is None and product in windows:
                    prism = self._opening_prism(product)
            if prism is None:
                for_kernel.append(product)
            else:
                prisms[product.id()] = prism
                bar.update()
        self.meshes = kernel_meshes(self.file, for_kernel, on_shape=bar.update)
        for product in for_kernel:
            if product.id() in kernel_only:
                continue  # doors are read from their meshes in their own frame
            mesh = self.meshes.get(product.id())
            prism = mesh.prism() if mesh is not None else None
            if prism is not None:
                prisms[product.id()] = prism
        return prisms

    def _opening_prism(self, element: ifcopenshell.entity_instance) -> Prism | None:
        # A window's opening is a plain box: its plan is the window's plan, for free.
        for fills in getattr(element, "FillsVoids", None) or ():
            return extruded_prism(fills.RelatingOpeningElement, self.placements)
        return None

    def _curtain_parts(self) -> list[tuple[ifcopenshell.entity_instance, WallKind, ifcopenshell.entity_instance]]:
        """Panels (IfcPlate) and mullions (IfcMember) of curtain walls, with their curtain wall.

        Curtain walls carry no body of their own: it lives in the aggregated parts.
        """
        parts = []
        for curtain in self.file.by_type("IfcCurtainWall"):
            for part in _decomposition(curtain):
                if part.is_a("IfcPlate"):
                    parts.append((part, WallKind.CURTAIN_PANEL, curtain))
                elif part.is_a("IfcMember"):
                    parts.append((part, WallKind.CURTAIN_MULLION, curtain))
        return parts

    # -- elements ------------------------------------------------------------------------------
    def _storeys(self) -> list[Storey]:
        storeys = []
        for storey in self.file.by_type("IfcBuildingStorey"):
            if storey.ObjectPlacement is not None:
                elevation = float(self.placements.of(storey)[2, 3])
            else:
                elevation = float(storey.Elevation or 0.0) * self.scale
            storeys.append(Storey(storey.GlobalId, storey.Name or storey.GlobalId, round(elevation, 4)))
        return sorted(storeys, key=lambda s: s.elevation_m)

    def _storey_id(self, element) -> str | None:
        storey = relations.storey_of(element)
        if storey is None:
            self.problems["not on any storey"].append(_label(element))
            return None
        return storey.GlobalId

    def _prism(self, element, what: str) -> Prism | None:
        prism = self.prisms.get(element.id())
        if prism is None or prism.footprint.is_empty:
            self.problems[f"{what} without geometry (skipped)"].append(_label(element))
            return None
        return prism

    def _spaces(self, spaces) -> list[Space]:
        out = []
        for space in spaces:
            prism = self._prism(space, "spaces")
            if prism is None:
                continue
            out.append(
                Space(
                    id=space.GlobalId,
                    name=(space.Name or "").strip(),
                    long_name=(space.LongName or "").strip(),
                    storey=self._storey_id(space),
                    footprint=prism.footprint,
                    properties=relations.properties(space),
                )
            )
        return out

    def _walls(self, walls, parts) -> list[Wall]:
        out = []
        for wall in walls:
            prism = self._prism(wall, "walls")
            if prism is None:
                continue
            materials, glass = relations.materials_of(wall)
            out.append(
                Wall(
                    id=wall.GlobalId,
                    name=wall.Name or "",
                    storey=self._storey_id(wall),
                    footprint=prism.footprint,
                    z_min_m=prism.z_min_m,
                    z_max_m=prism.z_max_m,
                    materials=materials,
                    is_glass=glass,
                )
            )
        for part, kind, curtain in parts:
            prism = self._prism(part, "curtain-wall parts")
            if prism is None:
                continue
            materials, glass = relations.materials_of(part)
            # A panel is glazing unless its material says otherwise (an opaque spandrel).
            glass = glass or (kind is WallKind.CURTAIN_PANEL and not materials)
            out.append(
                Wall(
                    id=part.GlobalId,
                    name=part.Name or curtain.Name or "",
                    storey=self._storey_id(curtain),
                    footprint=prism.footprint,
                    z_min_m=prism.z_min_m,
                    z_max_m=prism.z_max_m,
                    materials=materials,
                    is_glass=glass,
                    kind=kind,
                    parent=curtain.GlobalId,
                )
            )
        return out

    def _windows(self, windows) -> list[Window]:
        out = []
        for window in windows:
            prism = self._prism(window, "windows")
            if prism is not None:
                out.append(
                    Window(window.GlobalId, window.Name or "", self._storey_id(window), prism.footprint,
                           prism.z_min_m, prism.z_max_m)
                )
        return out

    def _columns(self, columns) -> list[Column]:
        out = []
        for column in columns:
            prism = self._prism(column, "columns")
            if prism is not None:
                out.append(
                    Column(column.GlobalId, column.Name or "", self._storey_id(column), prism.footprint,
                           prism.z_min_m, prism.z_max_m, relations.materials_of(column)[0])
                )
        return out

    def _verticals(self, verticals) -> list[VerticalConnection]:
        out = []
        for element in verticals:
            pieces = [element, *_vertical_parts(element)]
            prisms = [self.prisms[p.id()] for p in pieces if p.id() in self.prisms]
            footprint = union_footprints(p.footprint for p in prisms)
            if footprint.is_empty:
                self.problems["stairs, ramps and lifts without geometry (skipped)"].append(_label(element))
                continue
            heights = (min(p.z_min_m for p in prisms), max(p.z_max_m for p in prisms))
            out.append(VerticalConnection(element.GlobalId, element.Name or "", str(_connection_kind(element)),
                                          self._storey_id(element), footprint, z_range_m=heights))
        return out

    def _landed(self, connections: list[VerticalConnection], storeys: list[Storey],
                spaces: list[Space]) -> list[VerticalConnection]:
        """The connections with the storeys and spaces each opens onto, and the stairwells drawn only as
        spaces; in a model of several storeys, those that reach a single one are said."""
        landed = [land(c, storeys, spaces) for c in connections]
        landed += stairwells(spaces, storeys, landed)
        alone = [f"{c.kind} {c.label!r}" for c in landed if len(c.landings) < 2]
        if alone and len(storeys) > 1:
            self.problems["stairs, ramps and lifts that reach only one storey (no way up or down)"].extend(alone)
        return landed

    def _derived(self, spaces: list[Space], storeys: list[Storey], obstacles, doors) -> list[Space]:
        """Rooms found from the walls and doors on each storey with no IfcSpace and, in a model that has
        some, with doors (on every storey, in place of the model's, when asked), named R-01, R-02, … over
        the building."""
        with_spaces = {s.storey for s in spaces}
        with_doors = {self._storey_of(d) for d in doors}
        kept = [s for s in spaces if not self.derive]
        derived: list[Space] = []
        for storey in storeys:
            # a storey left without IfcSpace in a model that has some elsewhere is a foundation or a roof
            # unless people walk in and out of it: it has doors
            if not self.derive and (storey.id in with_spaces or (spaces and storey.id not in with_doors)):
                continue
            low, high = storey.elevation_m + DERIVE_BAND_M[0], storey.elevation_m + DERIVE_BAND_M[1]
            plans = [o.footprint for o in obstacles if o.storey == storey.id and o.z_min_m < high and o.z_max_m > low]
            plans += [self._door_frame(d).footprint for d in doors if self._storey_of(d) == storey.id]
            found = derive_rooms(plans) if plans else []
            for footprint in found:
                number = len(derived) + 1
                derived.append(Space(f"{storey.id}:R-{number:02d}", f"R-{number:02d}", "", storey.id, footprint,
                                     derived=True))
            if found:
                self.notes.append(f"{len(found)} rooms derived from the walls and doors of {storey.name} "
                                  f"({'asked for' if self.derive else 'it has no IfcSpace'}): R-…")
        return kept + derived

    def _door_frame(self, door) -> DoorFrame:
        """A door's plan frame from its placement and mesh (metres)."""
        width = (door.OverallWidth or 0.0) * self.scale or None
        height = (door.OverallHeight or 0.0) * self.scale or None
        return door_frame(self.placements.of(door), self.meshes.get(door.id()), width, height)

    def _storey_of(self, element) -> str | None:
        storey = relations.storey_of(element)
        return storey.GlobalId if storey is not None else None

    def _bounded(self, spaces: list[Space], walls: list[Wall], windows: list[Window]) -> list[Space]:
        """Spaces with the materials and glazing of what bounds them, storey by storey."""
        by_storey: dict[str | None, list[Boundary]] = defaultdict(list)
        for wall in walls:
            by_storey[wall.storey].append(Boundary(wall.footprint, wall.materials, wall.is_glass))
        for window in windows:
            by_storey[window.storey].append(Boundary(window.footprint, (), True))
        trees = {k: STRtree([b.footprint for b in v]) for k, v in by_storey.items()}
        out = []
        for space in spaces:
            boundaries = by_storey.get(space.storey, [])
            if not boundaries:
                out.append(space)
                continue
            materials, glazed = bounding_summary(space.footprint, boundaries, trees[space.storey])
            out.append(replace(space, wall_materials=materials, glazed_fraction=glazed))
        return out

    def _doors(self, doors, spaces: list[Space], walls: dict[str, Wall]) -> list[Door]:
        sb_links = relations.space_boundary_links(self.file) if self.use_sb else {}
        known = {s.id for s in spaces}
        by_storey: dict[str | None, list[Space]] = defaultdict(list)
        for space in spaces:
            by_storey[space.storey].append(space)
        indexes = {k: SpaceIndex(v) for k, v in by_storey.items()}
        everywhere = SpaceIndex(spaces)
        out = []
        for door in doors:
            storey = self._storey_id(door)
            if self.meshes.get(door.id()) is None:
                self.problems["doors without geometry (placed from their attributes)"].append(_label(door))
            host = relations.host_element(door)
            if host is None:
                self.problems["doors in no wall opening (no host wall)"].append(_label(door))
            host_wall = walls.get(host.GlobalId) if host is not None else None
            frame = seat_in_wall(self._door_frame(door), host_wall.footprint if host_wall else None)
            thickness = frame.depth_m
            behind, front = probe_sides(frame, thickness, indexes.get(storey, everywhere) if spaces else everywhere)
            probed = _unique([s.id for s in (behind, front) if s is not None])
            boundary = sorted(known & sb_links.get(door.id(), set()))
            if len(boundary) >= 2 or (boundary and len(probed) < 2):
                linked, source = _unique([*(p for p in probed if p in boundary), *boundary]), LinkSource.SPACE_BOUNDARY
            elif probed:
                linked, source = probed, LinkSource.GEOMETRY
            else:
                linked, source = [], LinkSource.NONE
            if len(linked) < 2 and spaces:
                self.problems["doors joining fewer than two spaces"].append(_label(door))
            operation = relations.door_operation(door)
            swings = not any(tag in operation for tag in _NO_SWING)
            out.append(
                Door(
                    id=door.GlobalId,
                    name=door.Name or "",
                    storey=storey,
                    centre=(round(frame.centre[0], 4), round(frame.centre[1], 4)),
                    width_m=round(frame.width_m, 4),
                    height_m=round(frame.height_m, 4),
                    normal=frame.normal,
                    operation=operation,
                    spaces=tuple(linked),
                    link_source=source,
                    swing_space=front.id if swings and front is not None and front.id in linked else None,
                    one_way=relations.is_one_way(door),
                    host_wall=host.GlobalId if host is not None else None,
                    wall_thickness_m=round(thickness, 4),
                    footprint=frame.footprint,
                    tag=str(getattr(door, "Tag", None) or "").strip(),
                )
            )
        return out

    def _holes(self) -> list[tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]]:
        """``(opening, wall)`` for each opening cut in a wall that no door or window fills."""
        out = []
        for hole in self.file.by_type("IfcOpeningElement"):
            if getattr(hole, "HasFillings", None):
                continue
            hosts = [rel.RelatingBuildingElement for rel in getattr(hole, "VoidsElements", None) or ()]
            if hosts and hosts[0] is not None and hosts[0].is_a("IfcWall"):
                out.append((hole, hosts[0]))
        return out

    def _wall_openings(self, holes, spaces: list[Space], walls: dict[str, Wall], storeys: list[Storey]) -> list[Door]:
        """Doorways without a door: holes in walls from the floor up to walking height, wide enough to
        pass. A hole higher up or lower down (a serving hatch, a duct) is no way through."""
        floor = {s.id: s.elevation_m for s in storeys}
        indexes = {k: SpaceIndex([s for s in spaces if s.storey == k]) for k in {s.storey for s in spaces}}
        out = []
        for hole, host in holes:
            prism, wall = self.prisms.get(hole.id()), walls.get(host.GlobalId)
            if prism is None or wall is None:
                continue
            base = floor.get(wall.storey or "", 0.0)
            if prism.z_min_m > base + SILL_M or prism.z_max_m < base + WALKING_HEIGHT_M:
                continue
            frame = _hole_frame(prism, wall)
            if frame is None or frame.width_m < MIN_OPENING_M:
                continue
            index = indexes.get(wall.storey)
            linked = _unique(s.id for s in probe_sides(frame, frame.depth_m, index) if s is not None) if index else []
            if len(linked) < 2 and spaces:
                self.problems["holes in walls (doorways without a door) joining fewer than two spaces"].append(
                    _label(hole))
            out.append(Door(
                id=hole.GlobalId, name=hole.Name or "", storey=wall.storey,
                centre=(round(frame.centre[0], 4), round(frame.centre[1], 4)), width_m=round(frame.width_m, 4),
                height_m=round(frame.height_m, 4), normal=frame.normal, operation=OPENING, spaces=tuple(linked),
                link_source=LinkSource.WALL_OPENING, host_wall=wall.id, wall_thickness_m=round(frame.depth_m, 4),
                footprint=frame.footprint, tag=str(getattr(hole, "Tag", None) or "").strip(),
            ))
        if out:
            self.notes.append(f"{len(out)} doorways without a door (holes in walls that nothing fills), passable")
        return out

    def _openings(self, spaces: list[Space], obstacles, storeys: list[Storey]) -> list[Door]:
        """Spaces that touch with no wall between them (open plan, room separation lines). A wall
        that starts above head height (the header over a passage) leaves the way open. An opening
        along the model's own room separation lines (VIRTUAL space boundaries) says so."""
        floor = {s.id: s.elevation_m for s in storeys}
        standing = [(o.storey, o.footprint) for o in obstacles
                    if getattr(o, "z_min_m", -math.inf) < floor.get(o.storey or "", 0.0) + HEADROOM_M]
        found = openings(spaces, standing, min_width_m=MIN_OPENING_M)
        separations = virtual_boundaries(self.file, self.placements) if self.use_sb and found else {}
        found = [replace(o, link_source=LinkSource.VIRTUAL_BOUNDARY) if _along(o, separations) else o for o in found]
        if found:
            virtual = sum(o.link_source is LinkSource.VIRTUAL_BOUNDARY for o in found)
            self.notes.append(f"{len(found)} openings: spaces that touch with no wall between them (open plan, "
                              f"room separation lines: {virtual} along the model's VIRTUAL space boundaries), "
                              "passable like doors")
        return found

    # -- file-level ------------------------------------------------------------------------------
    def _unit_scale(self) -> float:
        try:
            return float(ifcopenshell.util.unit.calculate_unit_scale(self.file))
        except Exception:  # a missing or malformed IfcUnitAssignment
            self.notes.append("the model's length unit cannot be read; assuming metres")
            return 1.0

    def _building_name(self) -> str:
        for cls in ("IfcBuilding", "IfcProject"):
            for entity in self.file.by_type(cls):
                if entity.Name:
                    return str(entity.Name)
        self.named_by_file = True
        return self.path.stem

    @staticmethod
    def _problem_line(what: str, names: list[str]) -> str:
        shown = ", ".join(names[:5]) + (f" (+{len(names) - 5} more)" if len(names) > 5 else "")
        return f"{len(names)} {what}: {shown}"


MIN_OPENING_M = 0.5  # narrower stretches between touching spaces are slivers, not ways through
HEADROOM_M = 2.0  # an element starting this far above its storey's floor stands over a way, not in it
DERIVE_BAND_M = (0.1, 1.8)  # what stands in this band above a floor bounds the rooms derived on it
SILL_M = 0.1  # a hole in a wall starting higher above the floor than this is a hatch or a window, no doorway
WALKING_HEIGHT_M = 1.8  # a doorway without a door reaches at least this high
SEPARATION_REACH_M = 0.15  # a room separation line this close to an opening's stretch runs along it


def _along(opening: Door, separations: dict[str, list]) -> bool:
    """Whether the model's room separation lines of the opening's spaces run along most of it."""
    near = opening.footprint.buffer(SEPARATION_REACH_M)
    shared = sum(line.intersection(near).length for space in opening.spaces for line in separations.get(space, ()))
    return shared >= opening.width_m / 2


def _hole_frame(prism: Prism, wall: Wall) -> DoorFrame | None:
    """A hole's plan frame: where it cuts its wall, as wide as that cut along the wall, as deep as the wall."""
    cut = prism.footprint.intersection(wall.footprint)
    if cut.is_empty or cut.area <= 0:
        return None
    corners = list(cut.minimum_rotated_rectangle.exterior.coords)[:4]
    sides = [(corners[i], corners[i + 1]) for i in range(2)]
    (x0, y0), (x1, y1) = max(sides, key=lambda s: math.dist(*s))  # the long side runs along the wall
    width = math.dist((x0, y0), (x1, y1))
    along = ((x1 - x0) / width, (y1 - y0) / width)
    centre = cut.centroid
    frame = DoorFrame((centre.x, centre.y), along, (-along[1], along[0]), width, prism.z_max_m - prism.z_min_m,
                      0.0, cut)
    return seat_in_wall(frame, wall.footprint)


def _connection_kind(element: ifcopenshell.entity_instance) -> str | None:
    """``stair``, ``ramp`` or ``lift``; None for a flight that is part of a stair or ramp (read with it)
    and for a transport element that is no lift or escalator (a crane, a moving walkway)."""
    if element.is_a("IfcStairFlight") or element.is_a("IfcRampFlight"):
        whole = ifcopenshell.util.element.get_aggregate(element)
        if whole is not None and (whole.is_a("IfcStair") or whole.is_a("IfcRamp")):
            return None
    if element.is_a("IfcTransportElement"):
        own = getattr(element, "PredefinedType", None) or getattr(element, "OperationType", None)
        typed = ifcopenshell.util.element.get_type(element)
        kind = str(own or (getattr(typed, "PredefinedType", None) if typed is not None else None) or "")
        return _TRANSPORT_KINDS.get(kind)
    return next(k for cls, k in _VERTICAL_CLASSES.items() if element.is_a(cls))


def _vertical_parts(element: ifcopenshell.entity_instance) -> list[ifcopenshell.entity_instance]:
    """The parts of a stair or ramp that make its plan: flights and landings, not railings."""
    return [
        part for part in _decomposition(element)
        if part.is_a("IfcStairFlight") or part.is_a("IfcRampFlight") or part.is_a("IfcSlab")
    ]


def _decomposition(element: ifcopenshell.entity_instance) -> list[ifcopenshell.entity_instance]:
    """The element's parts, nested, in the file's order (IfcOpenShell gives a set: its order changes
    from one run to the next, and with it the order of the building's walls)."""
    return sorted(ifcopenshell.util.element.get_decomposition(element), key=lambda part: part.id())


def _label(element: ifcopenshell.entity_instance) -> str:
    name = getattr(element, "Name", None)
    return f"{element.is_a()} {name!r} ({element.GlobalId})" if name else f"{element.is_a()} {element.GlobalId}"


def _unique(items: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(items))
