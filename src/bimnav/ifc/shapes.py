"""Plan footprints and height ranges of IFC products, in world metres.

Most building elements in real models are vertical extrusions of a planar profile
(IfcExtrudedAreaSolid of a rectangle or polyline): their footprint is the profile itself, put
through the placement chain, with no geometry kernel at all. That fast path covers almost every
wall, column and space in the models we meet. Everything else (breps, tessellations, mapped
items, clippings that cut the plan) goes through ``ifcopenshell.geom``'s iterator, with opening
subtraction disabled: openings dominate kernel time in real files, and a plan footprint of a
wall keeps its door openings closed anyway (doors are carved by the grid from site state).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import ifcopenshell
import ifcopenshell.geom
import ifcopenshell.util.placement
import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from bimnav.geometry.polygons import Footprint, union_footprints
from bimnav.ifc.profiles import axis2placement, curve_points, mapping_target, profile_rings, unit

# Representation identifiers that are not the solid body of an element.
_NOT_BODY = {"Axis", "FootPrint", "Box", "Annotation", "Profile", "Reference", "Clearance", "CoG"}
_VERTICAL = 0.999  # |cos| above which a direction counts as vertical


@dataclass(frozen=True)
class Prism:
    """A plan footprint and the heights it spans (absolute world metres)."""

    footprint: Footprint
    z_min_m: float
    z_max_m: float


@dataclass(frozen=True)
class Mesh:
    """Triangles from the geometry kernel, world metres: ``verts`` N×3, ``faces`` M×3 (none for a door's
    body read without the kernel: its vertices only, those of the kernel's mesh)."""

    verts: np.ndarray
    faces: np.ndarray

    def prism(self) -> Prism | None:
        if len(self.faces) == 0:
            return None
        tri = self.verts[self.faces][:, :, :2]
        # Faces seen edge-on from above (the sides of a wall) project to slivers; skip them.
        u, v = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        tri = tri[area > 1e-8]
        if len(tri) == 0:
            return None
        rings = np.concatenate([tri, tri[:, :1]], axis=1)
        footprint = union_footprints(shapely.polygons(rings))
        return Prism(footprint, float(self.verts[:, 2].min()), float(self.verts[:, 2].max()))


class Placements:
    """World transforms of IFC placements, in metres, each computed once.

    Real files share placements along deep chains (site, building, storey, element); walking
    each chain again for every product dominated import time.
    """

    def __init__(self, unit_scale: float):
        self.unit_scale = unit_scale
        self._local: dict[int, np.ndarray] = {}
        self._axis: dict[int, np.ndarray] = {}
        # a product's body items and their transforms (shapes.body_items), by STEP id and whether mapped
        self.bodies: dict[tuple[int, bool], list[tuple[ifcopenshell.entity_instance, np.ndarray]] | None] = {}

    def of(self, product: ifcopenshell.entity_instance) -> np.ndarray:
        """The 4×4 world transform of a product's ObjectPlacement (identity when it has none)."""
        placement = getattr(product, "ObjectPlacement", None)
        return self.local(placement) if placement is not None else np.eye(4)

    def local(self, placement: ifcopenshell.entity_instance) -> np.ndarray:
        key = placement.id()
        cached = self._local.get(key)
        if cached is not None:
            return cached
        if placement.is_a("IfcLocalPlacement"):
            matrix = self.axis(placement.RelativePlacement)
            if placement.PlacementRelTo is not None:
                matrix = self.local(placement.PlacementRelTo) @ matrix
        else:  # IfcGridPlacement and other rarities
            matrix = np.array(ifcopenshell.util.placement.get_local_placement(placement), dtype=float)
            matrix[:3, 3] *= self.unit_scale
        self._local[key] = matrix
        return matrix

    def axis(self, placement: ifcopenshell.entity_instance | None) -> np.ndarray:
        """An IfcAxis2Placement2D/3D as a 4×4 matrix, translation in metres."""
        if placement is None:
            return np.eye(4)
        key = placement.id()
        cached = self._axis.get(key)
        if cached is None:
            cached = axis2placement(placement, self.unit_scale)
            self._axis[key] = cached
        return cached


def body_representation(product: ifcopenshell.entity_instance) -> ifcopenshell.entity_instance | None:
    """The 'Body' shape representation of a product, or its first solid-looking one."""
    shape = getattr(product, "Representation", None)
    if shape is None:
        return None
    candidates = [r for r in shape.Representations if r.RepresentationIdentifier not in _NOT_BODY]
    for rep in candidates:
        if rep.RepresentationIdentifier == "Body":
            return rep
    return candidates[0] if candidates else None


def body_items(product: ifcopenshell.entity_instance, placements: Placements, *,
               mapped: bool = True) -> list[tuple[ifcopenshell.entity_instance, np.ndarray]] | None:
    """The items of a product's body, each with its 4×4 world transform (metres), a mapped item's
    (``mapped``) replaced by the items it maps; None when it has none, or a mapping the reading leaves to
    the kernel (or ``mapped`` is False and it has one). Found once a product (``placements`` keeps them)."""
    key = (product.id(), mapped)
    if key not in placements.bodies:
        placements.bodies[key] = _body_items(product, placements, mapped)
    return placements.bodies[key]


def _body_items(product: ifcopenshell.entity_instance, placements: Placements,
                mapped: bool) -> list[tuple[ifcopenshell.entity_instance, np.ndarray]] | None:
    rep = body_representation(product)
    if rep is None or not rep.Items:
        return None
    out: list[tuple[ifcopenshell.entity_instance, np.ndarray]] = []
    pending = [(item, placements.of(product)) for item in reversed(rep.Items)]
    while pending:
        item, matrix = pending.pop()
        if item.is_a() != "IfcMappedItem":
            out.append((item, matrix))
            continue
        source, target = item.get_argument(0), item.get_argument(1)  # MappingSource, MappingTarget
        operator = mapping_target(target, placements.unit_scale) if mapped else None
        if operator is None:
            return None
        mapped_items = source.get_argument(1).Items  # MappedRepresentation
        if any(_circle(i) for i in mapped_items):
            return None  # as before mapped items were read: the kernel's circle, not a 32-gon
        inner = matrix @ operator @ placements.axis(source.get_argument(0))  # MappingOrigin
        pending += [(i, inner) for i in reversed(mapped_items)]
    return out


def _circle(item: ifcopenshell.entity_instance) -> bool:
    while item.is_a() == "IfcBooleanClippingResult":
        item = item.FirstOperand
    return item.is_a() == "IfcExtrudedAreaSolid" and item.SweptArea.is_a() == "IfcCircleProfileDef"


def extruded_prism(product: ifcopenshell.entity_instance, placements: Placements, *, mapped: bool = True,
                   sideways: bool = False) -> Prism | None:
    """The prism of a product whose body is made only of vertical extrusions (of mapped items, with
    ``mapped``) and, with ``sideways``, of extrusions of profiles standing upright (a door's or window's
    frame: their plan, not their section at every height), else None.

    None means "ask the geometry kernel", never "no geometry".
    """
    items = body_items(product, placements, mapped=mapped)
    if items is None:
        return None
    prisms = []
    for item, matrix in items:
        prism = _item_prism(item, matrix, placements, sideways)
        if prism is None:
            return None
        prisms.append(prism)
    footprint = prisms[0].footprint if len(prisms) == 1 else union_footprints(p.footprint for p in prisms)
    if footprint.is_empty:
        return None
    return Prism(footprint, min(p.z_min_m for p in prisms), max(p.z_max_m for p in prisms))


def body_points(product: ifcopenshell.entity_instance, placements: Placements) -> np.ndarray | None:
    """The vertices (world metres, N×3) of a body made only of extrusions of polygons, mapped or not, in
    any direction: the vertices of the kernel's mesh of it; else None (ask the kernel)."""
    items = body_items(product, placements)
    if items is None:
        return None
    points = []
    for item, matrix in items:
        if item.is_a() != "IfcExtrudedAreaSolid" or item.SweptArea.is_a() == "IfcCircleProfileDef":
            return None  # a circle the kernel meshes with vertices of its own
        rings = profile_rings(item.SweptArea)
        if rings is None:
            return None
        base, sweep = _extrusion(item, matrix, placements, np.vstack(rings))
        points += [base, base + sweep]
    return np.vstack(points)


def _extrusion(item: ifcopenshell.entity_instance, matrix: np.ndarray, placements: Placements,
               profile: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An extrusion's profile points in the world (N×3, metres) and the vector it is swept along."""
    world = matrix @ placements.axis(item.Position)
    pts = np.asarray(profile, dtype=float)[:, :2] * placements.unit_scale
    base = (np.column_stack([pts, np.zeros(len(pts)), np.ones(len(pts))]) @ world.T)[:, :3]
    direction = world[:3, :3] @ np.array(unit(item.ExtrudedDirection.DirectionRatios))
    return base, direction * float(item.Depth) * placements.unit_scale


def _item_prism(item: ifcopenshell.entity_instance, matrix: np.ndarray, placements: Placements,
                sideways: bool = False) -> Prism | None:
    kind = item.is_a()
    if kind == "IfcBooleanClippingResult":
        # A clipping by planes that face up or down (a sloped roof, a floor) trims heights, not
        # the plan; any other clipping may cut the plan and goes to the kernel.
        if not _clips_only_heights(item, matrix, placements):
            return None
        return _item_prism(item.FirstOperand, matrix, placements)
    if kind != "IfcExtrudedAreaSolid":
        return None
    scale = placements.unit_scale
    world = matrix @ placements.axis(item.Position)
    if abs(world[2, 2]) < _VERTICAL:  # the profile plane is not horizontal
        return _upright_profile_prism(item, matrix, placements) if sideways and abs(world[2, 2]) < 1e-9 else None
    direction = world[:3, :3] @ np.array(unit(item.ExtrudedDirection.DirectionRatios))
    if abs(direction[2]) < _VERTICAL:
        return None
    rings = profile_rings(item.SweptArea)
    if rings is None:
        return None
    world_rings = []
    for ring in rings:
        pts = np.asarray(ring, dtype=float)[:, :2] * scale
        homo = np.column_stack([pts, np.zeros(len(pts)), np.ones(len(pts))])
        world_rings.append((homo @ world.T)[:, :2])
    if len(world_rings[0]) < 3:
        return None
    footprint = Polygon(world_rings[0], [r for r in world_rings[1:] if len(r) >= 3])
    if not footprint.is_valid:
        footprint = union_footprints([footprint])
    z0 = float(world[2, 3])
    z1 = z0 + float(item.Depth) * scale * float(direction[2])
    return Prism(footprint, min(z0, z1), max(z0, z1))


def _upright_profile_prism(item: ifcopenshell.entity_instance, matrix: np.ndarray,
                           placements: Placements) -> Prism | None:
    """The plan of a profile standing upright swept along a vector: in plan the profile is a segment, swept a
    parallelogram, the hull of its points where the sweep starts and ends (the union of the kernel's faces)."""
    rings = profile_rings(item.SweptArea)
    if rings is None or item.SweptArea.is_a() == "IfcCircleProfileDef":
        return None
    base, sweep = _extrusion(item, matrix, placements, rings[0])
    ends = np.vstack([base, base + sweep])
    plan = shapely.convex_hull(shapely.multipoints(ends[:, :2]))
    if not isinstance(plan, Polygon) or plan.area <= 0.0:
        return None
    return Prism(plan, float(ends[:, 2].min()), float(ends[:, 2].max()))


def _clips_only_heights(item: ifcopenshell.entity_instance, matrix: np.ndarray, placements: Placements) -> bool:
    while item.is_a("IfcBooleanClippingResult"):
        half_space = item.SecondOperand
        if not half_space.is_a("IfcHalfSpaceSolid") or half_space.is_a("IfcPolygonalBoundedHalfSpace"):
            return False
        surface = half_space.BaseSurface
        if not surface.is_a("IfcPlane"):
            return False
        normal = matrix[:3, :3] @ placements.axis(surface.Position)[:3, 2]
        if abs(normal[2]) < 0.7:
            return False
        item = item.FirstOperand
    return True


def kernel_meshes(
    ifc_file: ifcopenshell.file,
    products: Iterable[ifcopenshell.entity_instance],
    *,
    on_shape: Callable[[int], None] | None = None,
    openings: bool = False,
) -> dict[int, Mesh]:
    """Triangle meshes (world metres) of ``products`` from ifcopenshell's multi-threaded iterator.

    Keys are STEP ids; ``on_shape`` is called with each one meshed. Products the kernel cannot mesh are
    absent. With ``openings`` the openings of walls and slabs are cut (what a 3-D world needs for its
    doorways); the import leaves them closed.
    """
    return Meshing(ifc_file, products, openings=openings).collect(on_shape)


class Meshing:
    """The kernel meshing ``products`` on every core from the moment it is made (its threads run while
    Python does other work); iterating it, or :meth:`collect`, waits for the meshes (see :func:`kernel_meshes`)."""

    def __init__(self, ifc_file: ifcopenshell.file, products: Iterable[ifcopenshell.entity_instance], *,
                 openings: bool = False) -> None:
        products = list(products)
        self._iterator = None
        if products:
            settings = ifcopenshell.geom.settings()
            # Local coordinates keep the kernel's cache of shared representations working (world
            # coordinates made it several times slower on real files); we place the vertices ourselves.
            settings.set("disable-opening-subtractions", not openings)
            settings.set("no-normals", True)
            iterator = ifcopenshell.geom.iterator(settings, ifc_file, os.cpu_count() or 1, include=products)
            self._iterator = iterator if iterator.initialize() else None

    def __iter__(self) -> Iterator[tuple[int, Mesh]]:
        """Each product's STEP id and mesh as the kernel gives them (once: the meshing is then used up)."""
        iterator, self._iterator = self._iterator, None
        while iterator is not None:
            shape = iterator.get()
            geometry = shape.geometry
            local = np.asarray(geometry.verts, dtype=float).reshape(-1, 3)
            transform = np.asarray(shape.transformation.matrix, dtype=float).reshape(4, 4).T  # column-major
            yield shape.id, Mesh(local @ transform[:3, :3].T + transform[:3, 3],
                                 np.asarray(geometry.faces, dtype=int).reshape(-1, 3))
            if not iterator.next():
                break

    def collect(self, on_shape: Callable[[int], None] | None = None) -> dict[int, Mesh]:
        meshes: dict[int, Mesh] = {}
        for key, mesh in self:
            meshes[key] = mesh
            if on_shape is not None:
                on_shape(key)
        return meshes


def virtual_boundaries(ifc_file: ifcopenshell.file, placements: Placements) -> dict[str, list[LineString]]:
    """The plan lines of each space's VIRTUAL space boundaries (Revit's room separation lines,
    ArchiCAD's virtual boundaries), by the space's GlobalId.

    A boundary's connection geometry lies in its space's frame: a vertical surface, either a curve
    swept up (IfcSurfaceOfLinearExtrusion) or a bounded plane (IfcCurveBoundedPlane), whose trace in
    plan is the line. Horizontal boundaries (to a void above or below) have no trace and are left out.
    """
    out: dict[str, list[LineString]] = {}
    for boundary in ifc_file.by_type("IfcRelSpaceBoundary"):
        element = boundary.RelatedBuildingElement
        virtual = boundary.PhysicalOrVirtualBoundary == "VIRTUAL" or (
            element is not None and element.is_a("IfcVirtualElement"))
        space = boundary.RelatingSpace
        surface = getattr(boundary.ConnectionGeometry, "SurfaceOnRelatingElement", None)
        if not virtual or space is None or not space.is_a("IfcSpace") or surface is None:
            continue
        try:
            line = _plan_line(surface, placements, placements.of(space))
        except (AttributeError, TypeError, ValueError, IndexError):  # an unusual or broken surface
            line = None
        if line is not None and line.length > 0.01:
            out.setdefault(space.GlobalId, []).append(line)
    return out


def _plan_line(surface: ifcopenshell.entity_instance, placements: Placements, space: np.ndarray) -> LineString | None:
    """A boundary surface's line in plan (world metres), or None for a horizontal or unread kind."""
    if surface.is_a("IfcSurfaceOfLinearExtrusion"):
        direction = np.array(surface.ExtrudedDirection.DirectionRatios[:3], float)
        if abs(direction[2]) < 0.9 * np.linalg.norm(direction):
            return None  # not swept upwards: no line in plan
        profile = surface.SweptCurve
        curve = profile.Curve if profile.is_a("IfcArbitraryOpenProfileDef") else profile.OuterCurve
        frame, swept = placements.axis(surface.Position), True
    elif surface.is_a("IfcCurveBoundedPlane"):
        curve, frame, swept = surface.OuterBoundary, placements.axis(surface.BasisSurface.Position), False
        if abs((space @ frame)[2, 2]) > 0.1:
            return None  # the plane's normal points up or down: a floor or a ceiling
    else:
        return None
    local = _boundary_points(curve)
    if local is None or len(local) < 2:
        return None
    local = np.column_stack([local * placements.unit_scale, np.zeros(len(local)), np.ones(len(local))])
    world = (local @ (space @ frame).T)[:, :2]
    return LineString(world) if swept else _plan_trace(world)  # a swept curve is the line itself


def _boundary_points(curve: ifcopenshell.entity_instance) -> np.ndarray | None:
    """The 2D vertices of a polyline, or of a composite curve of polylines, in the file's units."""
    if curve.is_a("IfcCompositeCurve"):  # Ifc2DCompositeCurve too
        parts = [curve_points(segment.ParentCurve) for segment in curve.Segments]
        found = [p for p in parts if p is not None]
        return np.vstack(found) if found and len(found) == len(parts) else None
    return curve_points(curve)


def _plan_trace(xy: np.ndarray) -> LineString:
    """The line in plan that a vertical surface's points stand on: from end to end of their extent."""
    mean = xy.mean(axis=0)
    _, _, axes = np.linalg.svd(xy - mean, full_matrices=False)
    along = (xy - mean) @ axes[0]
    return LineString([mean + along.min() * axes[0], mean + along.max() * axes[0]])
