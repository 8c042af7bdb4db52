"""Authoring the demo building as a real IFC4 file with ``ifcopenshell.api``.

The layout is the plain data of :mod:`bimnav.building.demo`; this module only writes it the way
authoring tools do: walls as extruded standard-case profiles with material layer sets, doors
filling openings cut in their host walls, door operation types on the door or on its
IfcDoorType, a curtain wall whose body lives in its aggregated IfcPlate panels and IfcMember
mullions, IfcSpaces with Name (number) and LongName, and IfcRelSpaceBoundary links from each
door to the two spaces it joins. GlobalIds are derived from element names, so the same
layout always writes the same file.
"""

from __future__ import annotations

import functools
import math
import uuid
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.aggregate
import ifcopenshell.api.context
import ifcopenshell.api.feature
import ifcopenshell.api.geometry
import ifcopenshell.api.material
import ifcopenshell.api.project
import ifcopenshell.api.pset
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.api.type
import ifcopenshell.api.unit
import ifcopenshell.guid
import ifcopenshell.util.shape_builder
import numpy as np

from bimnav.building import demo as layout
from bimnav.building.scenario import Scenario
from bimnav.errors import UnknownRoomError
from bimnav.ifc.scenario import write_scenario

_NAMESPACE = uuid.UUID("9f6c1a52-4c1e-4a8e-9b0e-6d3b2f1e7a10")
ROOM_INSET_M = layout.EXTERIOR_THICKNESS_M / 2.0  # spaces are drawn to the wall faces


def write_demo_building(path: str | Path, *, as_built: bool = False, upper_floor: bool = False) -> Path:
    """Write the demo building to ``path`` (IFC4) and return the path; with ``as_built``, the variant
    that differs from it as a built site does (:data:`bimnav.building.demo.AS_BUILT_WALLS` and
    :data:`~bimnav.building.demo.AS_BUILT_SCENARIO`: a wall not built, an extra partition, pallets
    against a door and in a corridor), its elements under the same GlobalIds. With ``upper_floor``,
    the building has a storey more over CORRIDOR EST (:data:`bimnav.building.demo.UPPER_ROOMS`),
    reached by a lift and a ramp; the ground floor is the same."""
    walls, scenario = (layout.AS_BUILT_WALLS, layout.AS_BUILT_SCENARIO) if as_built else (layout.WALLS, layout.SCENARIO)
    return write_demo_state(path, walls, scenario, upper_floor=upper_floor)


def write_demo_state(path: str | Path, walls: tuple[layout.DemoWall, ...], scenario: Scenario, *,
                     upper_floor: bool = False) -> Path:
    """Write the demo building as one state of its site to ``path`` (IFC4) and return the path: the
    ground floor's ``walls`` (the layout's doors need their host walls) and ``scenario`` (its boxes are
    the pallets on site), every element under the GlobalId its name gives it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_authored(tuple(walls), scenario, upper_floor), encoding="utf-8")
    return path


@functools.cache
def _authored(walls: tuple[layout.DemoWall, ...], scenario: Scenario, upper_floor: bool) -> str:
    """The demo model's STEP text, authored once a process (a second of IfcOpenShell's API calls; the
    same model each time: its GlobalIds come from fixed keys)."""
    return _DemoAuthor(walls=walls, scenario=scenario, upper_floor=upper_floor).build().to_string()


def demo_guid(ifc_class: str, key: str) -> str:
    """The GlobalId the demo's author gives the element of ``ifc_class`` named ``key`` (a wall's, a
    door's, a room's number), in every file it writes."""
    return _guid(f"{ifc_class}:{key}")


def _guid(key: str) -> str:
    return ifcopenshell.guid.compress(uuid.uuid5(_NAMESPACE, key).hex)


class _DemoAuthor:
    def __init__(self, *, walls: tuple[layout.DemoWall, ...], scenario: Scenario, upper_floor: bool = False) -> None:
        self.upper_floor = upper_floor
        self.z0 = 0.0  # the elevation of the storey being authored
        self.wall_layout = walls
        self.scenario = scenario
        self.f = ifcopenshell.api.project.create_file(version="IFC4")
        self.shape = ifcopenshell.util.shape_builder.ShapeBuilder(self.f)
        self.keyed: set[str] = set()

    def _entity(self, ifc_class: str, key: str, **attributes) -> ifcopenshell.entity_instance:
        entity = ifcopenshell.api.root.create_entity(self.f, ifc_class=ifc_class, name=attributes.pop("Name", None))
        entity.GlobalId = _guid(f"{ifc_class}:{key}")
        self.keyed.add(entity.GlobalId)
        for name, value in attributes.items():
            setattr(entity, name, value)
        return entity

    def build(self) -> ifcopenshell.file:
        f = self.f
        project = self._entity("IfcProject", "project", Name="bimnav demo building")
        units = [ifcopenshell.api.unit.add_si_unit(f, unit_type=t)
                 for t in ("LENGTHUNIT", "AREAUNIT", "VOLUMEUNIT", "PLANEANGLEUNIT")]
        ifcopenshell.api.unit.assign_unit(f, units=units)
        f.by_type("IfcUnitAssignment")[0].Units = tuple(units)  # the API keeps them in a set
        model = ifcopenshell.api.context.add_context(f, context_type="Model")
        self.body = ifcopenshell.api.context.add_context(
            f, context_type="Model", context_identifier="Body", target_view="MODEL_VIEW", parent=model
        )
        site = self._entity("IfcSite", "site", Name="Site")
        building = self._entity("IfcBuilding", "building", Name=layout.BUILDING_NAME)
        write_scenario(f, building, self._scenario_by_global_id())
        self.storey = self._entity("IfcBuildingStorey", "storey", Name=layout.STOREY_NAME, Elevation=0.0)
        ifcopenshell.api.aggregate.assign_object(f, products=[site], relating_object=project)
        ifcopenshell.api.aggregate.assign_object(f, products=[building], relating_object=site)
        ifcopenshell.api.aggregate.assign_object(f, products=[self.storey], relating_object=building)
        for product in (site, building, self.storey):
            ifcopenshell.api.geometry.edit_object_placement(f, product=product, matrix=np.eye(4))

        self.materials = self._material_sets()
        self.spaces = {room.number: self._space(room) for room in layout.ROOMS}
        self.walls = {wall.name: self._wall(wall) for wall in self.wall_layout}
        for door in layout.DOORS:
            self._door(door)
        self._curtain_wall()
        self._columns()
        self._windows()
        self._stair()
        if self.upper_floor:
            self._upper_floor(building)
        self._settle_global_ids()
        return f

    def _settle_global_ids(self) -> None:
        """Make the file byte-stable: GlobalIds for what the API created on its own (relationships),
        and relationship members in creation order (the API keeps them in sets)."""
        for entity in self.f.by_type("IfcRoot"):
            if entity.GlobalId not in self.keyed:
                entity.GlobalId = _guid(f"{entity.is_a()}#{entity.id()}")
        for rel in self.f.by_type("IfcRelationship"):
            for attribute in ("RelatedObjects", "RelatedElements"):
                members = getattr(rel, attribute, None)
                if members:
                    setattr(rel, attribute, tuple(sorted(members, key=lambda e: e.id())))

    # -- materials ---------------------------------------------------------------------------
    def _material_sets(self) -> dict[str, ifcopenshell.entity_instance]:
        sets = {}
        single: dict[str, ifcopenshell.entity_instance] = {}
        for key, names in layout.MATERIALS.items():
            layer_set = ifcopenshell.api.material.add_material_set(self.f, name=key, set_type="IfcMaterialLayerSet")
            for name in names:
                if name not in single:
                    single[name] = ifcopenshell.api.material.add_material(self.f, name=name, category=key)
                layer = ifcopenshell.api.material.add_layer(self.f, layer_set=layer_set, material=single[name])
                layer.LayerThickness = 0.05
            sets[key] = layer_set
        self.single_materials = single
        return sets

    def _material(self, name: str, category: str) -> ifcopenshell.entity_instance:
        if name not in self.single_materials:
            self.single_materials[name] = ifcopenshell.api.material.add_material(self.f, name=name, category=category)
        return self.single_materials[name]

    # -- geometry ------------------------------------------------------------------------------
    def _place(self, product, origin, x_axis=(1.0, 0.0)) -> None:
        x = np.array([x_axis[0], x_axis[1], 0.0])
        matrix = np.eye(4)
        matrix[:3, 0] = x
        matrix[:3, 1] = np.cross([0.0, 0.0, 1.0], x)
        matrix[:3, 3] = (origin[0], origin[1], self.z0 + (origin[2] if len(origin) > 2 else 0.0))
        ifcopenshell.api.geometry.edit_object_placement(self.f, product=product, matrix=matrix)

    def _box(self, product, x0, y0, x1, y1, z0, height) -> None:
        """An axis-aligned box body: a rectangle extruded up, placed at its corner."""
        self._place(product, (x0, y0, z0))
        profile = self.shape.rectangle(size=(x1 - x0, y1 - y0))
        solid = self.shape.extrude(self.shape.profile(profile), magnitude=height)
        rep = self.shape.get_representation(self.body, [solid])
        ifcopenshell.api.geometry.assign_representation(self.f, product=product, representation=rep)

    def _contain(self, *products) -> None:
        for product in products:  # one at a time: the API re-places a batch in set order
            ifcopenshell.api.spatial.assign_container(self.f, products=[product], relating_structure=self.storey)

    def _scenario_by_global_id(self) -> Scenario:
        """The scenario as the file keeps it: its rooms by their spaces' GlobalIds (a copy of the file whose
        rooms are renamed keeps its scenario)."""
        ids = {name: _guid(f"IfcSpace:{room.number}") for room in (*layout.ROOMS, *layout.UPPER_ROOMS)
               for name in (room.number, room.name)}

        def room_id(name: str) -> str:
            if name not in ids:
                raise UnknownRoomError(f"no room called {name!r} in the demo building")
            return ids[name]

        scenario, dropped = self.scenario.resolved(room_id)
        assert not dropped, dropped  # the demo's scenario names its own rooms
        return scenario

    # -- elements ------------------------------------------------------------------------------
    def _space(self, room: layout.DemoRoom) -> ifcopenshell.entity_instance:
        space = self._entity("IfcSpace", room.number, Name=room.number, LongName=room.name)
        d = ROOM_INSET_M
        self._place(space, (0.0, 0.0, 0.0))
        outline = self.shape.polyline(
            [(room.x0 + d, room.y0 + d), (room.x1 - d, room.y0 + d), (room.x1 - d, room.y1 - d), (room.x0 + d, room.y1 - d)],
            closed=True,
        )
        solid = self.shape.extrude(self.shape.profile(outline), magnitude=layout.STOREY_HEIGHT_M)
        rep = self.shape.get_representation(self.body, [solid])
        ifcopenshell.api.geometry.assign_representation(self.f, product=space, representation=rep)
        ifcopenshell.api.aggregate.assign_object(self.f, products=[space], relating_object=self.storey)
        return space

    def _wall(self, spec: layout.DemoWall) -> ifcopenshell.entity_instance:
        wall = self._entity("IfcWall", spec.name, Name=spec.name, PredefinedType="STANDARD")
        (x0, y0), (x1, y1) = spec.start, spec.end
        length = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        # Run each wall half a thickness past its ends, so that corners close.
        extend = layout.EXTERIOR_THICKNESS_M / 2.0
        self._place(wall, (x0 - ux * extend, y0 - uy * extend, 0.0), (ux, uy))
        rep = ifcopenshell.api.geometry.add_wall_representation(
            self.f, context=self.body, length=length + 2 * extend, height=layout.WALL_HEIGHT_M,
            thickness=spec.thickness_m, offset=-spec.thickness_m / 2.0,
        )
        ifcopenshell.api.geometry.assign_representation(self.f, product=wall, representation=rep)
        ifcopenshell.api.material.assign_material(
            self.f, products=[wall], type="IfcMaterialLayerSet", material=self.materials[spec.material]
        )
        self._contain(wall)
        return wall

    def _door(self, spec: layout.DemoDoor) -> None:
        host = layout.wall(spec.wall)
        (x0, y0), (x1, y1) = host.start, host.end
        length = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        # +Y of the door points into the room its panels swing to (IFC's convention).
        towards = layout.room(spec.swing_room or spec.rooms[1])
        cx, cy = spec.centre
        nx, ny = -uy, ux
        tx, ty = (towards.x0 + towards.x1) / 2 - cx, (towards.y0 + towards.y1) / 2 - cy
        if nx * tx + ny * ty < 0:
            nx, ny = -nx, -ny
        along = (ny, -nx)  # so that along × normal points up
        origin = (cx - along[0] * spec.width_m / 2, cy - along[1] * spec.width_m / 2, 0.0)

        door = self._entity(
            "IfcDoor", spec.name, Name=spec.name, PredefinedType="DOOR",
            OverallWidth=spec.width_m, OverallHeight=spec.height_m,
        )
        if spec.operation_on_type:
            door_type = self._entity("IfcDoorType", spec.name, Name=f"Type {spec.name}", PredefinedType="DOOR",
                                     OperationType=spec.operation)
            ifcopenshell.api.type.assign_type(self.f, related_objects=[door], relating_type=door_type,
                                              should_map_representations=False)
        else:
            door.OperationType = spec.operation
        self._place(door, origin, along)
        rep = ifcopenshell.api.geometry.add_door_representation(
            self.f, context=self.body, overall_height=spec.height_m, overall_width=spec.width_m,
            operation_type=spec.operation,  # type: ignore[arg-type]  # the layout's operations are IFC's
        )
        assert rep is not None, f"no representation for door {spec.name}"
        ifcopenshell.api.geometry.assign_representation(self.f, product=door, representation=rep)
        if spec.one_way:
            pset = ifcopenshell.api.pset.add_pset(self.f, product=door, name="BIMNAV_DoorNavigation")
            ifcopenshell.api.pset.edit_pset(self.f, pset=pset, properties={"OneWay": True})

        opening = self._entity("IfcOpeningElement", spec.name, Name=f"Opening {spec.name}", PredefinedType="OPENING")
        depth = host.thickness_m + 0.1
        self._place(opening, (origin[0] - nx * depth / 2, origin[1] - ny * depth / 2, 0.0), along)
        profile = self.shape.rectangle(size=(spec.width_m, depth))
        solid = self.shape.extrude(self.shape.profile(profile), magnitude=spec.height_m)
        ifcopenshell.api.geometry.assign_representation(
            self.f, product=opening, representation=self.shape.get_representation(self.body, [solid])
        )
        ifcopenshell.api.feature.add_feature(self.f, feature=opening, element=self.walls[spec.wall])
        ifcopenshell.api.feature.add_filling(self.f, opening=opening, element=door)
        self._contain(door)
        for number in spec.rooms:
            self._entity(
                "IfcRelSpaceBoundary", f"{spec.name}:{number}", RelatingSpace=self.spaces[number],
                RelatedBuildingElement=door, PhysicalOrVirtualBoundary="PHYSICAL",
                InternalOrExternalBoundary="INTERNAL",
            )

    def _curtain_wall(self) -> None:
        curtain = self._entity("IfcCurtainWall", "CW-SUD", Name="CW-SUD")
        self._place(curtain, (0.0, 0.0, 0.0))
        self._contain(curtain)
        glass = self._material(layout.CURTAIN_PANEL_MATERIAL, "glass")
        aluminium = self._material(layout.CURTAIN_MULLION_MATERIAL, "metal")
        x_start, x_end = layout.CURTAIN_WALL_X
        y = layout.CURTAIN_WALL_Y
        count = max(1, round((x_end - x_start) / layout.CURTAIN_PANEL_WIDTH_M))
        step = (x_end - x_start) / count
        mw, md = layout.CURTAIN_MULLION_SIZE_M
        pt = layout.CURTAIN_PANEL_THICKNESS_M
        parts, panels, mullions = [], [], []
        for i in range(count + 1):
            x = x_start + i * step
            mullion = self._entity("IfcMember", f"CW-SUD-M{i:02d}", Name=f"Mullion {i + 1}", PredefinedType="MULLION")
            self._box(mullion, x - mw / 2, y - md / 2, x + mw / 2, y + md / 2, 0.0, layout.WALL_HEIGHT_M)
            parts.append(mullion)
            mullions.append(mullion)
            if i < count:
                panel = self._entity("IfcPlate", f"CW-SUD-P{i:02d}", Name=f"Panel {i + 1}", PredefinedType="CURTAIN_PANEL")
                self._box(panel, x + mw / 2, y - pt / 2, x + step - mw / 2, y + pt / 2, 0.0, layout.WALL_HEIGHT_M)
                parts.append(panel)
                panels.append(panel)
        for part in parts:  # one at a time: the API re-places a batch in set order
            ifcopenshell.api.aggregate.assign_object(self.f, products=[part], relating_object=curtain)
        ifcopenshell.api.material.assign_material(self.f, products=panels, type="IfcMaterial", material=glass)
        ifcopenshell.api.material.assign_material(self.f, products=mullions, type="IfcMaterial", material=aluminium)

    def _columns(self) -> None:
        concrete = self._material("Concrete", "concrete")
        half = layout.COLUMN_SIZE_M / 2
        columns = []
        for i, (x, y) in enumerate(layout.COLUMNS):
            column = self._entity("IfcColumn", f"C{i + 1}", Name=f"C{i + 1}", PredefinedType="COLUMN")
            self._box(column, x - half, y - half, x + half, y + half, 0.0, layout.WALL_HEIGHT_M)
            columns.append(column)
        ifcopenshell.api.material.assign_material(self.f, products=columns, type="IfcMaterial", material=concrete)
        self._contain(*columns)

    def _windows(self) -> None:
        for i, (wall_name, centre_y, width) in enumerate(layout.WINDOWS):
            host = layout.wall(wall_name)
            x = host.start[0]
            t = host.thickness_m
            window = self._entity("IfcWindow", f"F{i + 1}", Name=f"F{i + 1}", PredefinedType="WINDOW",
                                  OverallWidth=width, OverallHeight=1.5)
            self._box(window, x - 0.02, centre_y - width / 2, x + 0.02, centre_y + width / 2, 0.9, 1.5)
            opening = self._entity("IfcOpeningElement", f"F{i + 1}", Name=f"Opening F{i + 1}", PredefinedType="OPENING")
            self._box(opening, x - t, centre_y - width / 2, x + t, centre_y + width / 2, 0.9, 1.5)
            ifcopenshell.api.feature.add_feature(self.f, feature=opening, element=self.walls[wall_name])
            ifcopenshell.api.feature.add_filling(self.f, opening=opening, element=window)
            self._contain(window)

    def _stair(self) -> None:
        x0, y0, x1, y1 = layout.STAIR_FOOTPRINT
        stair = self._entity("IfcStair", "ST1", Name="ESCALIER 1", PredefinedType="STRAIGHT_RUN_STAIR")
        self._place(stair, (0.0, 0.0, 0.0))
        flight = self._entity("IfcStairFlight", "ST1-F1", Name="Flight 1", PredefinedType="STRAIGHT")
        self._box(flight, x0, y0, x1, y1, 0.0, layout.STOREY_HEIGHT_M)
        ifcopenshell.api.aggregate.assign_object(self.f, products=[flight], relating_object=stair)
        self._contain(stair)

    def _upper_floor(self, building) -> None:
        """The storey over CORRIDOR EST, then the lift and the ramp from the ground floor up to it."""
        ground = self.storey
        upper = self._entity("IfcBuildingStorey", "storey-upper", Name=layout.UPPER_STOREY_NAME,
                             Elevation=layout.UPPER_ELEVATION_M)
        ifcopenshell.api.aggregate.assign_object(self.f, products=[upper], relating_object=building)
        matrix = np.eye(4)
        matrix[2, 3] = layout.UPPER_ELEVATION_M
        ifcopenshell.api.geometry.edit_object_placement(self.f, product=upper, matrix=matrix)
        self.storey, self.z0 = upper, layout.UPPER_ELEVATION_M
        self.spaces |= {room.number: self._space(room) for room in layout.UPPER_ROOMS}
        self.walls |= {wall.name: self._wall(wall) for wall in layout.UPPER_WALLS}
        for door in layout.UPPER_DOORS:
            self._door(door)
        self.storey, self.z0 = ground, 0.0
        x0, y0, x1, y1 = layout.LIFT_FOOTPRINT
        lift = self._entity("IfcTransportElement", "LIFT1", Name="ASCENSEUR 1", PredefinedType="ELEVATOR")
        self._box(lift, x0, y0, x1, y1, 0.0, 2.4)  # the cab, on the ground floor; its shaft is the spaces over it
        self._contain(lift)
        x0, y0, x1, y1 = layout.RAMP_FOOTPRINT
        ramp = self._entity("IfcRamp", "RAMP1", Name="RAMPE 1", PredefinedType="STRAIGHT_RUN_RAMP")
        self._place(ramp, (0.0, 0.0, 0.0))
        flight = self._entity("IfcRampFlight", "RAMP1-F1", Name="Ramp flight 1", PredefinedType="STRAIGHT")
        self._box(flight, x0, y0, x1, y1, 0.0, layout.UPPER_ELEVATION_M)
        ifcopenshell.api.aggregate.assign_object(self.f, products=[flight], relating_object=ramp)
        self._contain(ramp)
