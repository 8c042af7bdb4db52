"""The building in 3-D for the page's 3-D view: the glTF binary ``bimnav export-3d`` writes, and one
element's class, name and property sets by its GlobalId.

Both read the model's IFC file, which the session's building was read from (``Building.source``), and
both are worked out in the render process (:class:`bimnav.app.server.exports.RenderProcess`), away from
the robot's control loop: meshing a model takes seconds (Office_A some 4 s). The glTF is made once
per building, kept in memory and beside the buildings read (:func:`bimnav.ifc.cache.derived`, keyed by
the file's bytes), so a server started again on the same model sends it at once; the render process
keeps the file open for the properties.
"""

from __future__ import annotations

import hashlib
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bimnav.app.server.exports import Export, RenderProcess, rendered_building
from bimnav.errors import BimnavError

if TYPE_CHECKING:
    from bimnav.ifc.properties import ElementProperties


@dataclass(frozen=True)
class _Building3D:
    key: str  # the building's file: one glTF per building


def gltf_export(source: str, renderer: RenderProcess) -> Export:
    """The glTF binary of the model at ``source``, made by ``renderer`` on the first request."""
    return Export(lambda: _Building3D(source), lambda _: renderer.call(_render_gltf))


def element(renderer: RenderProcess, global_id: str) -> ElementProperties:
    """The class, name, storey and property sets of the model's element ``global_id``
    (:class:`bimnav.errors.UnknownElementError` when no element has it)."""
    return renderer.call(_element, global_id)


# -- in the render process ----------------------------------------------------------------------------
_OPENED: dict[str, Any] = {}  # the model files opened (IfcOpenShell's), by path


def _render_gltf() -> bytes:
    from bimnav.ifc import cache

    path = Path(rendered_building().source)
    content = _model_bytes(path)
    return cache.derived("gltf", (hashlib.blake2b(content, digest_size=20).hexdigest(),), lambda: _write(path))


def _write(path: Path) -> bytes:
    from bimnav.app.exports.gltf import write_gltf
    from bimnav.ifc.bodies import read_bodies

    bodies = read_bodies(path)
    if not bodies.bodies:
        raise BimnavError(f"{path.name}: no element has a body to draw in 3-D")
    with tempfile.TemporaryDirectory(prefix="bimnav-gltf-") as folder:
        return write_gltf(bodies, Path(folder) / "building.glb").path.read_bytes()


def _element(global_id: str) -> ElementProperties:
    from bimnav.ifc.properties import element_properties
    from bimnav.ifc.source import open_ifc

    source = rendered_building().source
    if source not in _OPENED:
        _model_bytes(Path(source))
        _OPENED[source] = open_ifc(source)
    return element_properties(_OPENED[source], global_id, source=source)


def _model_bytes(path: Path) -> bytes:
    """The model file's bytes; :class:`ModelFileError` when it cannot be read."""
    try:
        return path.read_bytes()
    except OSError as exc:
        raise ModelFileError(f"the building's model file {str(path)!r} cannot be read ({exc.strerror}): "
                             "the 3-D view needs the IFC file the server was started on") from None


class ModelFileError(BimnavError):
    """The model file the building was read from is gone (or was never one: a building made in code)."""
