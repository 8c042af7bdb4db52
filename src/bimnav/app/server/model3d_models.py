"""What the 3-D view's endpoints give (``/api/model/elements/{global_id}``, ``/api/scan``): a picked element's
identity and property sets, and the robot's latest scan in the map frame (see :mod:`.models` for the
conventions)."""

from __future__ import annotations

from pydantic import BaseModel, Field

from bimnav.app.server.models import Point

Value = str | float | int | bool | None


class ElementView(BaseModel):
    """One element of the model, as a BIM viewer shows it when it is picked."""

    global_id: str
    ifc_class: str = Field(..., description="its IFC class, e.g. IfcWallStandardCase")
    name: str
    storey: str | None = Field(..., description="the GlobalId of its storey (null: on none)")
    storey_name: str | None
    property_sets: dict[str, dict[str, Value]] = Field(
        ..., description="its property and quantity sets by name (its type's, overridden by its own): name -> value")


class ScanView(BaseModel):
    """The robot's latest lidar sweep, each return as a point of the map, at the height of the scan plane."""

    time_s: float | None = Field(..., description="when it was taken, the robot's clock (null: no scan yet)")
    storey: str = Field(..., description="the GlobalId of the storey it was taken on")
    height_m: float = Field(..., description="the scan plane above the storey's floor (the robot's lidar height)")
    points: list[Point] = Field(..., description="the returns, world metres (beams that returned nothing left out)")
