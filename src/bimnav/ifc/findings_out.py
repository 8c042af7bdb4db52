"""The survey's findings back into IFC, in a copy: each newly seen element an IfcBuildingElementProxy in its
space (its seen footprint extruded through the lidar's band: how high it stands is not known), with a
``BIMNAV_NewElement`` property set of its evidence; each as-built deviation a ``BIMNAV_Deviation``
property set on the element it concerns (the wall not built, the door found closed or blocked), or, for a
partition the model lacks, on a proxy of its own where the robot saw it."""

from __future__ import annotations

import json
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.geometry
import ifcopenshell.api.pset
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.util.representation
import ifcopenshell.util.shape_builder
import ifcopenshell.util.unit
import numpy as np
from shapely import wkt
from shapely.geometry import Point

from bimnav.building import Building
from bimnav.errors import BimnavError
from bimnav.ifc.source import open_ifc

ELEMENT_PSET = "BIMNAV_NewElement"
DEVIATION_PSET = "BIMNAV_Deviation"
ELEMENT_TYPE = "Element not in the model (bimnav)"
PARTITION_TYPE = "Partition not in the model (bimnav)"
SEEN_HEIGHT_M = 1.0  # the top of the lidar's band: what it saw stands at least this high


def write_findings(source: str | Path, target: str | Path, building: Building, *, new_elements: Sequence[Mapping],
                   deviations: Sequence[Mapping]) -> Path:
    """Copy ``source`` (the model ``building`` was read from) to ``target`` with the findings added:
    ``new_elements`` as the site store lists them, ``deviations`` as :meth:`Deviation.to_dict` gives
    them. The source file is never modified."""
    source, target = Path(source), Path(target)
    if source.resolve() == target.resolve():
        raise BimnavError(f"{target}: write the findings into a copy, not over the model itself")
    model = open_ifc(source)
    writer = _Writer(model, building, source)
    for element in new_elements:
        proxy = writer.proxy(element["id"], ELEMENT_TYPE, element["storey"], element["footprint_wkt"])
        writer.pset(proxy, ELEMENT_PSET, {
            "ElementId": element["id"], "Scans": int(element["scans"]), "Poses": int(element["poses"]),
            "Returns": int(element["points"]), "AreaM2": float(element["area_m2"]),
            "FirstSeenS": float(element["first_s"]), "LastSeenS": float(element["last_s"]),
            "Footprint": element["footprint_wkt"]})
    for deviation in deviations:
        if deviation["element"] is None:
            host = writer.proxy(deviation["id"], PARTITION_TYPE, deviation["storey"], deviation["footprint_wkt"])
        else:
            try:
                host = model.by_guid(deviation["element"])
            except RuntimeError:
                raise BimnavError(f"deviation {deviation['id']}: no element {deviation['element']} in {source}") from None
        evidence = deviation["evidence"]
        writer.pset(host, DEVIATION_PSET, {
            "DeviationId": deviation["id"], "Kind": deviation["kind"], "Title": deviation["title"],
            "Confidence": float(deviation["confidence"]), "Summary": deviation["summary"],
            "Scans": int(evidence.get("scans", 0)), "RelatedGlobalIds": json.dumps(deviation["global_ids"]),
            "FirstSeenS": float(deviation["first_s"]), "LastSeenS": float(deviation["last_s"]),
            "Footprint": deviation["footprint_wkt"]})
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(target.suffix + ".partial")
    model.write(str(partial))
    shutil.move(partial, target)  # a crash mid-write leaves no half file under the real name
    return target


class _Writer:
    def __init__(self, model: ifcopenshell.file, building: Building, source: Path):
        self.model, self.building, self.source = model, building, source
        self.scale = float(ifcopenshell.util.unit.calculate_unit_scale(model))
        self.containers = {e.GlobalId: e for e in model.by_type("IfcSpatialStructureElement")}
        self.context = ifcopenshell.util.representation.get_context(model, "Model", "Body", "MODEL_VIEW") or \
            ifcopenshell.util.representation.get_context(model, "Model")
        self.shape = ifcopenshell.util.shape_builder.ShapeBuilder(model)

    def proxy(self, name: str, object_type: str, storey: str | None, footprint_wkt: str):
        footprint = wkt.loads(footprint_wkt)
        proxy = ifcopenshell.api.root.create_entity(self.model, ifc_class="IfcBuildingElementProxy", name=name)
        proxy.ObjectType = object_type
        floor = next((s.elevation_m for s in self.building.storeys if s.id == storey), 0.0)
        matrix = np.eye(4)
        matrix[2, 3] = floor / self.scale
        ifcopenshell.api.geometry.edit_object_placement(self.model, product=proxy, matrix=matrix, is_si=False)
        if self.context is not None and footprint.geom_type == "Polygon" and not footprint.is_empty:
            outline = [(x / self.scale, y / self.scale) for x, y in list(footprint.exterior.coords)[:-1]]
            solid = self.shape.extrude(self.shape.profile(self.shape.polyline(outline, closed=True)),
                                       magnitude=SEEN_HEIGHT_M / self.scale)
            ifcopenshell.api.geometry.assign_representation(
                self.model, product=proxy, representation=self.shape.get_representation(self.context, [solid]))
        centre = footprint.centroid
        space = next((s for s in self.building.spaces_on(storey) if not s.derived and s.footprint.contains(
            Point(centre.x, centre.y))), None)
        container = self.containers.get(space.id if space is not None else "") or self.containers.get(storey or "")
        if container is None:
            raise BimnavError(f"{name}: no space or storey {storey!r} in {self.source} to put it in")
        ifcopenshell.api.spatial.assign_container(self.model, products=[proxy], relating_structure=container)
        return proxy

    def pset(self, product, name: str, properties: dict) -> None:
        pset = ifcopenshell.api.pset.add_pset(self.model, product=product, name=name)
        ifcopenshell.api.pset.edit_pset(self.model, pset=pset, properties=properties)
