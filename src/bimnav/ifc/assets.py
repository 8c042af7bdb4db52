"""Found assets, in and out of IFC: each an IfcBuildingElementProxy in its space (or storey), with a
``BIMNAV_Asset`` property set holding the beacon id, the estimate, its uncertainty and the time."""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path

import ifcopenshell
import ifcopenshell.api.geometry
import ifcopenshell.api.pset
import ifcopenshell.api.root
import ifcopenshell.api.spatial
import ifcopenshell.util.element
import ifcopenshell.util.unit
import numpy as np

from bimnav.building import Asset
from bimnav.errors import BimnavError
from bimnav.ifc.source import open_ifc

PSET = "BIMNAV_Asset"
OBJECT_TYPE = "UWB beacon (bimnav)"


def write_assets(source: str | Path, target: str | Path, assets: Sequence[Asset]) -> Path:
    """Copy ``source`` to ``target`` with the assets added; the source file is never modified."""
    source, target = Path(source), Path(target)
    if source.resolve() == target.resolve():
        raise BimnavError(f"{target}: write the assets into a copy, not over the model itself")
    model = open_ifc(source)
    scale = float(ifcopenshell.util.unit.calculate_unit_scale(model))
    by_id = {e.GlobalId: e for e in model.by_type("IfcSpatialStructureElement")}
    for asset in assets:
        proxy = ifcopenshell.api.root.create_entity(model, ifc_class="IfcBuildingElementProxy", name=asset.name or asset.id)
        proxy.ObjectType = OBJECT_TYPE
        matrix = np.eye(4)
        matrix[:3, 3] = np.asarray(asset.position) / scale
        ifcopenshell.api.geometry.edit_object_placement(model, product=proxy, matrix=matrix, is_si=False)
        container = by_id.get(asset.space or "") or by_id.get(asset.storey or "")
        if container is None:
            raise BimnavError(f"asset {asset.id}: no space or storey {asset.space or asset.storey!r} in {source}")
        ifcopenshell.api.spatial.assign_container(model, products=[proxy], relating_structure=container)
        pset = ifcopenshell.api.pset.add_pset(model, product=proxy, name=PSET)
        ifcopenshell.api.pset.edit_pset(model, pset=pset, properties={
            "BeaconId": asset.id, "X": float(asset.position[0]), "Y": float(asset.position[1]),
            "Z": float(asset.position[2]), "StdX": float(asset.std_m[0]), "StdY": float(asset.std_m[1]),
            "Detections": int(asset.detections), "DetectedAt": asset.detected_at,
        })
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(target.suffix + ".partial")
    model.write(str(partial))
    shutil.move(partial, target)  # a crash mid-write leaves no half file under the real name
    return target


def read_assets(model: ifcopenshell.file, storey_of, space_ids: set[str]) -> list[Asset]:
    """The assets bimnav wrote into a model (proxies with a BIMNAV_Asset property set)."""
    found = []
    for proxy in model.by_type("IfcBuildingElementProxy"):
        values = ifcopenshell.util.element.get_psets(proxy).get(PSET)
        if not values:
            continue
        container = ifcopenshell.util.element.get_container(proxy)
        space = container.GlobalId if container is not None and container.GlobalId in space_ids else None
        storey = storey_of(proxy)
        found.append(Asset(
            id=str(values.get("BeaconId", proxy.Name or proxy.GlobalId)), name=proxy.Name or "",
            storey=storey.GlobalId if storey is not None else None, space=space,
            position=(float(values.get("X", 0.0)), float(values.get("Y", 0.0)), float(values.get("Z", 0.0))),
            std_m=(float(values.get("StdX", 0.0)), float(values.get("StdY", 0.0))),
            detections=int(values.get("Detections", 0)), detected_at=str(values.get("DetectedAt", "")),
            global_id=proxy.GlobalId,
        ))
    return found
