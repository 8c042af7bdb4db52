"""The ways through: doors with the spaces they join, holes in walls that nothing fills, and the
openings between spaces that touch with no wall between them — all read as :class:`Door`."""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import replace

import ifcopenshell
from shapely.geometry import LineString

from bimnav.building.model import Column, Door, LinkSource, Space, Storey, VerticalConnection, Wall, Window
from bimnav.building.passages import OPENING, openings
from bimnav.ifc import relations
from bimnav.ifc.context import Entities, ReadContext, unique
from bimnav.ifc.doors import DoorFrame, SpaceIndex, probe_sides, seat_in_wall
from bimnav.ifc.shapes import Prism, virtual_boundaries

MIN_OPENING_M = 0.5  # narrower stretches between touching spaces are slivers, not ways through
HEADROOM_M = 2.0  # an element starting this far above its storey's floor stands over a way, not in it
SILL_M = 0.1  # a hole in a wall starting higher above the floor than this is a hatch or a window, no doorway
WALKING_HEIGHT_M = 1.8  # a doorway without a door reaches at least this high
SEPARATION_REACH_M = 0.15  # a room separation line this close to an opening's stretch runs along it
_NO_SWING = ("SLIDING", "ROLLINGUP", "REVOLVING", "FOLDING", "DOUBLE_SWING", "DOUBLE_DOOR_DOUBLE_SWING")

Hole = tuple[ifcopenshell.entity_instance, ifcopenshell.entity_instance]
Obstacle = Wall | Column | Window | VerticalConnection


def read_doors(context: ReadContext, doors: Entities, spaces: list[Space],
               walls: dict[str, Wall]) -> list[Door]:
    """Each door, seated in its host wall, with the spaces it joins: from the space boundaries where
    they name two, else from probing both sides of the door across its wall."""
    sb_links = relations.space_boundary_links(context.file) if context.use_sb else {}
    known = {s.id for s in spaces}
    by_storey: dict[str | None, list[Space]] = defaultdict(list)
    for space in spaces:
        by_storey[space.storey].append(space)
    indexes = {k: SpaceIndex(v) for k, v in by_storey.items()}
    everywhere = SpaceIndex(spaces)
    out = []
    for door in doors:
        storey = context.storey_id(door)
        if context.meshes.get(door.id()) is None:
            context.problem("doors without geometry (placed from their attributes)", door)
        host = relations.host_element(door)
        if host is None:
            context.problem("doors in no wall opening (no host wall)", door)
        host_wall = walls.get(host.GlobalId) if host is not None else None
        frame = seat_in_wall(context.door_frame(door), host_wall.footprint if host_wall else None)
        behind, front = probe_sides(frame, frame.depth_m, indexes.get(storey, everywhere) if spaces else everywhere)
        probed = unique([s.id for s in (behind, front) if s is not None])
        linked, source = _links(probed, sorted(known & sb_links.get(door.id(), set())))
        if len(linked) < 2 and spaces:
            context.problem("doors joining fewer than two spaces", door)
        operation = relations.door_operation(door)
        swings = not any(tag in operation for tag in _NO_SWING)
        out.append(Door(
            id=door.GlobalId, name=door.Name or "", storey=storey,
            centre=(round(frame.centre[0], 4), round(frame.centre[1], 4)), width_m=round(frame.width_m, 4),
            height_m=round(frame.height_m, 4), normal=frame.normal, operation=operation,
            spaces=tuple(linked), link_source=source,
            swing_space=front.id if swings and front is not None and front.id in linked else None,
            one_way=relations.is_one_way(door), host_wall=host.GlobalId if host is not None else None,
            wall_thickness_m=round(frame.depth_m, 4), footprint=frame.footprint,
            tag=str(getattr(door, "Tag", None) or "").strip(),
        ))
    return out


def _links(probed: list[str], boundary: list[str]) -> tuple[list[str], LinkSource]:
    """The spaces a door joins and where that comes from: the space boundaries when they name two (or
    name one and geometry finds fewer than two), else geometry, else nothing."""
    if len(boundary) >= 2 or (boundary and len(probed) < 2):
        return unique([*(p for p in probed if p in boundary), *boundary]), LinkSource.SPACE_BOUNDARY
    if probed:
        return probed, LinkSource.GEOMETRY
    return [], LinkSource.NONE


def wall_holes(ifc_file: ifcopenshell.file) -> list[Hole]:
    """``(opening, wall)`` for each opening cut in a wall that no door or window fills."""
    out = []
    for hole in ifc_file.by_type("IfcOpeningElement"):
        if getattr(hole, "HasFillings", None):
            continue
        hosts = [rel.RelatingBuildingElement for rel in getattr(hole, "VoidsElements", None) or ()]
        if hosts and hosts[0] is not None and hosts[0].is_a("IfcWall"):
            out.append((hole, hosts[0]))
    return out


def read_wall_openings(context: ReadContext, holes: list[Hole], spaces: list[Space], walls: dict[str, Wall],
                       storeys: list[Storey]) -> list[Door]:
    """Doorways without a door: holes in walls from the floor up to walking height, wide enough to
    pass. A hole higher up or lower down (a serving hatch, a duct) is no way through."""
    floor = {s.id: s.elevation_m for s in storeys}
    indexes = {k: SpaceIndex([s for s in spaces if s.storey == k]) for k in {s.storey for s in spaces}}
    out = []
    for hole, host in holes:
        prism, wall = context.prisms.get(hole.id()), walls.get(host.GlobalId)
        if prism is None or wall is None:
            continue
        base = floor.get(wall.storey or "", 0.0)
        if prism.z_min_m > base + SILL_M or prism.z_max_m < base + WALKING_HEIGHT_M:
            continue
        frame = _hole_frame(prism, wall)
        if frame is None or frame.width_m < MIN_OPENING_M:
            continue
        index = indexes.get(wall.storey)
        linked = unique(s.id for s in probe_sides(frame, frame.depth_m, index) if s is not None) if index else []
        if len(linked) < 2 and spaces:
            context.problem("holes in walls (doorways without a door) joining fewer than two spaces", hole)
        out.append(Door(
            id=hole.GlobalId, name=hole.Name or "", storey=wall.storey,
            centre=(round(frame.centre[0], 4), round(frame.centre[1], 4)), width_m=round(frame.width_m, 4),
            height_m=round(frame.height_m, 4), normal=frame.normal, operation=OPENING, spaces=tuple(linked),
            link_source=LinkSource.WALL_OPENING, host_wall=wall.id, wall_thickness_m=round(frame.depth_m, 4),
            footprint=frame.footprint, tag=str(getattr(hole, "Tag", None) or "").strip(),
        ))
    if out:
        context.notes.append(f"{len(out)} doorways without a door (holes in walls that nothing fills), passable")
    return out


def read_openings(context: ReadContext, spaces: list[Space], obstacles: Sequence[Obstacle],
                  storeys: list[Storey]) -> list[Door]:
    """Spaces that touch with no wall between them (open plan, room separation lines). A wall
    that starts above head height (the header over a passage) leaves the way open. An opening
    along the model's own room separation lines (VIRTUAL space boundaries) says so."""
    floor = {s.id: s.elevation_m for s in storeys}
    standing = [(o.storey, o.footprint) for o in obstacles
                if getattr(o, "z_min_m", -math.inf) < floor.get(o.storey or "", 0.0) + HEADROOM_M]
    found = openings(spaces, standing, min_width_m=MIN_OPENING_M)
    separations = virtual_boundaries(context.file, context.placements) if context.use_sb and found else {}
    found = [replace(o, link_source=LinkSource.VIRTUAL_BOUNDARY) if _along(o, separations) else o for o in found]
    if found:
        virtual = sum(o.link_source is LinkSource.VIRTUAL_BOUNDARY for o in found)
        context.notes.append(f"{len(found)} openings: spaces that touch with no wall between them (open plan, "
                             f"room separation lines: {virtual} along the model's VIRTUAL space boundaries), "
                             "passable like doors")
    return found


def _along(opening: Door, separations: dict[str, list[LineString]]) -> bool:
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
