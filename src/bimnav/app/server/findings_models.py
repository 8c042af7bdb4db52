"""What the findings' endpoints give (``/api/deviations``, ``/api/elements``): the as-built deviations
and the elements the robot saw that the model lacks, as pydantic models (see :mod:`.models` for the
conventions)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from bimnav.app.server.models import Outline


class DeviationView(BaseModel):
    """One as-built deviation (see :class:`bimnav.navigation.deviation_record.Deviation`)."""

    id: str
    kind: Literal["wall_not_built", "extra_partition", "door_closed", "door_blocked"]
    title: str
    storey: str | None
    element: str | None = Field(description="the IFC GlobalId of the model's element concerned (none: a partition "
                                            "the model lacks)")
    global_ids: list[str] = Field(description="every GlobalId it concerns, the element first, then the spaces")
    x: float
    y: float
    confidence: float = Field(ge=0.0, le=1.0)
    footprint_wkt: str
    summary: str
    first_s: float
    last_s: float
    evidence: dict = Field(description="what the robot saw: points, poses, scans, and per kind beams or elements")


class Deviations(BaseModel):
    deviations: list[DeviationView]


class NewElement(BaseModel):
    """What the robot keeps seeing where the model has free floor (see :mod:`bimnav.navigation.element_finder`)."""

    id: str
    storey: str | None
    outline: Outline
    area_m2: float
    scans: int = Field(..., description="scans that saw it")
    poses: int = Field(..., description="distinct robot poses it was seen from")


class NewElements(BaseModel):
    elements: list[NewElement]
