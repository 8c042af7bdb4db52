"""Tight rooms authored as real IFC4 files with ``ifcopenshell.api``: an L-shaped room of some 8 m²
with a solid block in one corner, a double door out to a hall, and no IfcSpace (the rooms are
derived from the walls and doors, as in a model exported without spaces)."""

from __future__ import annotations

import math
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.feature
import ifcopenshell.api.geometry
import ifcopenshell.api.project
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.unit
import ifcopenshell.util.shape_builder
import numpy as np

THICKNESS_M = 0.2
HEIGHT_M = 3.0
DOOR_WIDTH_M = 1.83


class _Author:
    def __init__(self) -> None:
        f = self.f = ifcopenshell.api.project.create_file(version="IFC4")
        self.shape = ifcopenshell.util.shape_builder.ShapeBuilder(f)
        project = ifcopenshell.api.root.create_entity(f, ifc_class="IfcProject", name="tight rooms")
        ifcopenshell.api.unit.assign_unit(f, units=[ifcopenshell.api.unit.add_si_unit(f, unit_type="LENGTHUNIT")])
        model = ifcopenshell.api.context.add_context(f, context_type="Model")
        self.body = ifcopenshell.api.context.add_context(f, context_type="Model", context_identifier="Body",
                                                         target_view="MODEL_VIEW", parent=model)
        site = ifcopenshell.api.root.create_entity(f, ifc_class="IfcSite", name="Site")
        building = ifcopenshell.api.root.create_entity(f, ifc_class="IfcBuilding", name="Tight rooms")
        self.storey = ifcopenshell.api.root.create_entity(f, ifc_class="IfcBuildingStorey", name="Ground")
        self.storey.Elevation = 0.0
        ifcopenshell.api.aggregate.assign_object(f, products=[site], relating_object=project)
        ifcopenshell.api.aggregate.assign_object(f, products=[building], relating_object=site)
        ifcopenshell.api.aggregate.assign_object(f, products=[self.storey], relating_object=building)
        for product in (site, building, self.storey):
            ifcopenshell.api.geometry.edit_object_placement(f, product=product, matrix=np.eye(4))

    def _place(self, product, origin, x_axis=(1.0, 0.0)) -> None:
        matrix = np.eye(4)
        matrix[:3, 0] = (x_axis[0], x_axis[1], 0.0)
        matrix[:3, 1] = np.cross([0.0, 0.0, 1.0], matrix[:3, 0])
        matrix[:3, 3] = (origin[0], origin[1], 0.0)
        ifcopenshell.api.geometry.edit_object_placement(self.f, product=product, matrix=matrix)

    def _contain(self, product) -> None:
        ifcopenshell.api.spatial.assign_container(self.f, products=[product], relating_structure=self.storey)

    def wall(self, name: str, start, end):
        """A wall on the axis ``start``–``end``, run half a thickness past both ends so corners close."""
        (x0, y0), (x1, y1) = start, end
        length = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        wall = ifcopenshell.api.root.create_entity(self.f, ifc_class="IfcWall", name=name)
        half = THICKNESS_M / 2
        self._place(wall, (x0 - ux * half, y0 - uy * half), (ux, uy))
        rep = ifcopenshell.api.geometry.add_wall_representation(
            self.f, context=self.body, length=length + THICKNESS_M, height=HEIGHT_M, thickness=THICKNESS_M,
            offset=-half)
        ifcopenshell.api.geometry.assign_representation(self.f, product=wall, representation=rep)
        self._contain(wall)
        return wall

    def door(self, name: str, host, centre, *, along=(1.0, 0.0), width_m: float = DOOR_WIDTH_M) -> None:
        """A double door of ``width_m`` in the wall ``host`` (whose axis runs ``along`` through ``centre``),
        filling an opening cut through it."""
        ax, ay = along
        origin = (centre[0] - ax * width_m / 2, centre[1] - ay * width_m / 2)
        door = ifcopenshell.api.root.create_entity(self.f, ifc_class="IfcDoor", name=name)
        door.PredefinedType, door.OperationType = "DOOR", "DOUBLE_DOOR_SINGLE_SWING"
        door.OverallWidth, door.OverallHeight = width_m, 2.1
        self._place(door, origin, along)
        rep = ifcopenshell.api.geometry.add_door_representation(
            self.f, context=self.body, overall_height=2.1, overall_width=width_m,
            operation_type="DOUBLE_DOOR_SINGLE_SWING")
        ifcopenshell.api.geometry.assign_representation(self.f, product=door, representation=rep)
        opening = ifcopenshell.api.root.create_entity(self.f, ifc_class="IfcOpeningElement", name=f"Opening {name}")
        depth = THICKNESS_M + 0.1
        nx, ny = -ay, ax
        self._place(opening, (origin[0] - nx * depth / 2, origin[1] - ny * depth / 2), along)
        solid = self.shape.extrude(self.shape.profile(self.shape.rectangle(size=(width_m, depth))), magnitude=2.1)
        ifcopenshell.api.geometry.assign_representation(
            self.f, product=opening, representation=self.shape.get_representation(self.body, [solid]))
        ifcopenshell.api.feature.add_feature(self.f, feature=opening, element=host)
        ifcopenshell.api.feature.add_filling(self.f, opening=opening, element=door)
        self._contain(door)

    def block(self, name: str, x0: float, y0: float, x1: float, y1: float) -> None:
        """A solid block (a concrete column) from the floor to the ceiling."""
        column = ifcopenshell.api.root.create_entity(self.f, ifc_class="IfcColumn", name=name)
        self._place(column, (x0, y0))
        solid = self.shape.extrude(self.shape.profile(self.shape.rectangle(size=(x1 - x0, y1 - y0))), magnitude=HEIGHT_M)
        ifcopenshell.api.geometry.assign_representation(
            self.f, product=column, representation=self.shape.get_representation(self.body, [solid]))
        self._contain(column)


def write_l_room(path: str | Path, *, corner: str = "NW") -> Path:
    """A hall (8 m × 4 m, wall axes) south of an L-shaped room (wall axes 0–3.5 m × 4–7 m less its
    north-east quarter 2–3.5 m × 5.5–7 m: 7.2 m² of floor between the walls' faces) joined by a 1.83 m
    double door in the wall between them; a 0.6 m block in the L's ``corner`` (NW: the far corner of
    its west arm; SW: beside the door's wall), which its interior point lies some 0.35 m from."""
    author = _Author()
    w = author.wall
    w("hall-south", (0.0, 0.0), (8.0, 0.0))
    w("hall-east", (8.0, 0.0), (8.0, 4.0))
    w("hall-west", (0.0, 0.0), (0.0, 7.2))
    between = w("between", (0.0, 4.0), (8.0, 4.0))
    w("l-east", (3.6, 4.0), (3.6, 5.6))
    w("l-notch-south", (2.1, 5.6), (3.6, 5.6))
    w("l-notch-west", (2.1, 5.6), (2.1, 7.2))
    w("l-north", (0.0, 7.2), (2.1, 7.2))
    author.door("DD1", between, (1.75, 4.0))
    t = THICKNESS_M / 2
    if corner == "NW":
        author.block("BLOCK", 0.0 + t, 6.5, 0.7, 7.2 - t)
    else:
        author.block("BLOCK", 2.9, 4.0 + t, 3.6 - t, 4.7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    author.f.write(str(path))
    return path
