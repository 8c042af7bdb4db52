"""``bimnav export-3d``: the building as a glTF 2.0 binary (``.glb``), one node per element.

The map frame of ``bimnav map`` (x east, y north, z up, metres) turned to glTF's +Y up, as its
specification requires: a point ``(x, y, z)`` of the map is ``(x, z, -y)`` in the file (a rotation
of -90° about x, so faces keep their winding). The scene's roots are the storeys, lowest first, each
a node whose children are its elements; an element's node is named by its GlobalId and carries its
IFC class, name, storey, materials and role in ``extras`` (``structure`` or ``contents``,
:func:`bimnav.ifc.bodies.role_of`: a viewer shows the whole model, and can hide what a construction site does
not have yet). Each node's translation (a double in the JSON) holds the element's place, its vertices
(single floats) are relative to it: a georeferenced model's large coordinates keep their millimetres.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pygltflib as gl

from bimnav._version import __version__
from bimnav.ifc.bodies import Bodies, Body
from bimnav.rosmsg.building_meshes import NO_STOREY, base_colour

# map (x, y, z) -> glTF (x, z, -y), as rows of a matrix applied to column vectors
MAP_TO_GLTF = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class GltfSummary:
    """What a written file holds."""

    path: Path
    elements: int
    storeys: int
    triangles: int
    materials: int


def to_gltf(points: np.ndarray) -> np.ndarray:
    """Map-frame points (N×3) in glTF's axes.

    >>> to_gltf(np.array([[1.0, 2.0, 3.0]])).tolist()  # east stays x, up becomes y, north becomes -z
    [[1.0, 3.0, -2.0]]
    """
    return np.asarray(points, dtype=float) @ MAP_TO_GLTF.T


def write_gltf(bodies: Bodies, path: Path) -> GltfSummary:
    """Write ``bodies`` as a GLB at ``path``; return what it holds."""
    doc = gl.GLTF2(asset=gl.Asset(generator=f"bimnav {__version__}", version="2.0"),
                   extras={"source": bodies.name, "frame": "map (ENU, REP 103) as glTF +Y up: (x, y, z) -> (x, z, -y)"})
    blob = bytearray()
    materials: dict[tuple[str, str], int] = {}
    element_nodes: dict[str | None, list[int]] = {}
    triangles = 0
    for body in bodies.bodies:
        mesh = _mesh(doc, blob, body, _material(doc, materials, body))
        origin = to_gltf(body.verts.min(axis=0, keepdims=True))[0]
        doc.nodes.append(gl.Node(name=body.id, mesh=mesh, translation=[float(v) for v in origin],
                                 extras=_extras(body)))
        element_nodes.setdefault(body.storey, []).append(len(doc.nodes) - 1)
        triangles += len(body.faces)
    doc.buffers.append(gl.Buffer(byteLength=len(blob)))
    roots = _storey_nodes(doc, bodies, element_nodes)
    doc.scenes.append(gl.Scene(name=bodies.name, nodes=roots))
    doc.scene = 0
    doc.set_binary_blob(bytes(blob))
    path.parent.mkdir(parents=True, exist_ok=True)
    doc.save_binary(str(path))
    return GltfSummary(path, len(bodies.bodies), len(roots), triangles, len(materials))


def _storey_nodes(doc: gl.GLTF2, bodies: Bodies, element_nodes: dict[str | None, list[int]]) -> list[int]:
    """A group node per storey that has elements (lowest first), then one for the elements on none."""
    roots = []
    groups: Iterable[tuple[str | None, str, dict]] = [
        (s.id, s.name, {"global_id": s.id, "ifc_class": "IfcBuildingStorey", "elevation_m": s.elevation_m})
        for s in bodies.storeys]
    for key, name, extras in [*groups, (None, NO_STOREY, {})]:
        children = element_nodes.get(key)
        if not children:
            continue
        doc.nodes.append(gl.Node(name=name, children=children, extras=extras or None))
        roots.append(len(doc.nodes) - 1)
    return roots


def _extras(body: Body) -> dict:
    return {"global_id": body.id, "ifc_class": body.ifc_class, "name": body.name, "storey": body.storey,
            "materials": list(body.materials), "material_class": body.material_class, "role": body.role}


def _material(doc: gl.GLTF2, materials: dict[tuple[str, str], int], body: Body) -> int:
    """The index of the material of the body's class and material class (made on first use)."""
    key = (body.ifc_class, body.material_class)
    found = materials.get(key)
    if found is not None:
        return found
    rgba = base_colour(body)  # the colours RViz and Foxglove show too
    glass = body.is_glass
    doc.materials.append(gl.Material(
        name=f"{body.ifc_class}/{body.material_class}",
        pbrMetallicRoughness=gl.PbrMetallicRoughness(baseColorFactor=list(rgba),
                                                     metallicFactor=0.8 if body.material_class == "metal" else 0.0,
                                                     roughnessFactor=0.1 if glass else 0.8),
        alphaMode=gl.BLEND if glass else gl.OPAQUE, doubleSided=True,
        extras={"ifc_class": body.ifc_class, "material_class": body.material_class}))
    materials[key] = len(doc.materials) - 1
    return materials[key]


def _mesh(doc: gl.GLTF2, blob: bytearray, body: Body, material: int) -> int:
    """The body's triangles as a mesh of one primitive, relative to its lowest corner."""
    local = to_gltf(body.verts - body.verts.min(axis=0)).astype(np.float32)
    indices = np.ascontiguousarray(body.faces, dtype=np.uint32).ravel()
    positions = _view(doc, blob, local.tobytes(), gl.ARRAY_BUFFER)
    doc.accessors.append(gl.Accessor(bufferView=positions, componentType=gl.FLOAT, count=len(local), type=gl.VEC3,
                                     min=[float(v) for v in local.min(axis=0)],
                                     max=[float(v) for v in local.max(axis=0)]))
    index_view = _view(doc, blob, indices.tobytes(), gl.ELEMENT_ARRAY_BUFFER)
    doc.accessors.append(gl.Accessor(bufferView=index_view, componentType=gl.UNSIGNED_INT, count=len(indices),
                                     type=gl.SCALAR, min=[int(indices.min())], max=[int(indices.max())]))
    primitive = gl.Primitive(attributes=gl.Attributes(POSITION=len(doc.accessors) - 2),
                             indices=len(doc.accessors) - 1, material=material, mode=gl.TRIANGLES)
    doc.meshes.append(gl.Mesh(name=body.id, primitives=[primitive]))
    return len(doc.meshes) - 1


def _view(doc: gl.GLTF2, blob: bytearray, data: bytes, target: int) -> int:
    """A buffer view of ``data``, appended to ``blob`` on a 4-byte boundary."""
    blob.extend(b"\0" * (-len(blob) % 4))
    doc.bufferViews.append(gl.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data), target=target))
    blob.extend(data)
    return len(doc.bufferViews) - 1
