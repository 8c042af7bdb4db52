"""The survey's findings, for the model's keepers: the as-built deviations as JSON, and every finding of
the site state as a BCF 3.0 file (:mod:`bimnav.app.exports.bcf`), what ``bimnav bcf`` writes."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import Response

from bimnav.app.server.dependencies import Session
from bimnav.app.server.findings_models import Deviations, DeviationView, NewElement, NewElements
from bimnav.errors import MissingExtraError
from bimnav.geometry.polygons import polygon_to_coords

router = APIRouter(prefix="/api", tags=["findings"])


@router.get("/deviations", summary="Where the robot found the site unlike its model, with the evidence")
def deviations(session: Session) -> Deviations:
    with session.lock:
        return Deviations(deviations=[DeviationView(**d.to_dict()) for d in session.site.deviations()])


@router.get("/elements", summary="What the robot keeps seeing that the model lacks, on the storey shown")
def elements(session: Session) -> NewElements:
    from shapely import wkt

    with session.lock:
        found = [e for e in session.site.new_elements() if e["storey"] == session.storey]
    return NewElements(elements=[NewElement(id=e["id"], storey=e["storey"], outline=polygon_to_coords(
        wkt.loads(e["footprint_wkt"])), area_m2=round(e["area_m2"], 2), scans=e["scans"], poses=e["poses"])
        for e in found])


@router.get("/findings.bcf", summary="The findings as a BCF 3.0 file (deviations, new elements, assets, ...)",
            response_class=Response,
            responses={200: {"content": {"application/octet-stream": {}}, "description": "a BCF 3.0 zip"},
                       501: {"description": "this installation cannot write BCF (bcf-client missing)"},
                       503: {"description": "the file is being built for other requests: try again shortly"}})
def findings_bcf(request: Request) -> Response:
    try:
        content = request.app.state.findings_bcf.get()  # bimnav.app.server.exports.findings_export
    except MissingExtraError as exc:
        raise HTTPException(501, str(exc)) from None
    return Response(content, media_type="application/octet-stream",
                    headers={"Content-Disposition": "attachment; filename=bimnav-findings.bcf"})
