"""What the page's 3-D view reads: the building as glTF, one element's properties, and the latest scan."""

from __future__ import annotations

from dataclasses import asdict

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import Response

from bimnav.app.server import model3d, views
from bimnav.app.server.dependencies import Session, problems
from bimnav.app.server.model3d_models import ElementView, ScanView

router = APIRouter(prefix="/api", tags=["3-D view"])
GLTF_BINARY = "model/gltf-binary"


@router.get("/building.glb", summary="The building in 3-D: the glTF binary of `bimnav export-3d`, one node per element",
            response_class=Response,
            responses={200: {"content": {GLTF_BINARY: {}},
                             "description": "a glTF 2.0 binary in the map frame turned to glTF's +Y up (map x, y, z "
                                            "-> x, z, -y), storeys as groups, each element a node named by its GlobalId"},
                       **problems(400, 404),
                       503: {"description": "the file is being built for other requests: try again shortly"}})
def building_glb(request: Request) -> Response:
    try:
        content = request.app.state.building_glb.get()  # bimnav.app.server.model3d.gltf_export
    except model3d.ModelFileError as exc:
        raise HTTPException(404, str(exc)) from None
    return Response(content, media_type=GLTF_BINARY)


@router.get("/model/elements/{global_id}", summary="One element of the model: its class, name, storey and property sets",
            responses=problems(404, 422))
def model_element(global_id: str, request: Request) -> ElementView:
    try:
        found = model3d.element(request.app.state.renderer, global_id)
    except model3d.ModelFileError as exc:
        raise HTTPException(404, str(exc)) from None
    return ElementView(**asdict(found))


@router.get("/scan", summary="The robot's latest lidar sweep as points of the map, at the scan plane's height")
def scan(session: Session) -> ScanView:
    return views.scan(session)
