"""The building's triangles for viewers: the bodies of ``export-3d`` (:func:`bimnav.ifc.bodies.read_bodies`)
grouped by storey and IFC class, each group a triangle list in the map frame with one colour.

What RViz gets as ``visualization_msgs/Marker`` of type ``TRIANGLE_LIST`` (:mod:`bimnav.ros2.convert`) and
Foxglove as a ``TriangleListPrimitive`` (:mod:`bimnav.app.telemetry.foxglove_live`): the same triangles as the
glTF file, and the same colours (:func:`base_colour`), glass see-through.

>>> from bimnav.ifc.bodies import Bodies, Body
>>> from bimnav.building.model import Storey
>>> wall = Body("w1", "IfcWallStandardCase", "W", "s1", (), "concrete", np.eye(3), np.array([[0, 1, 2]]))
>>> groups = triangle_groups(Bodies("b", (Storey("s1", "L1", 0.0),), (wall,)))
>>> [(g.key, g.points.shape, g.rgba) for g in groups]
[('L1/IfcWall', (3, 3), (0.7, 0.7, 0.68, 1.0))]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the bodies are read where IfcOpenShell is imported; here they are plain data
    from bimnav.ifc.bodies import Bodies, Body

NO_STOREY = "(no storey)"
GLASS_ALPHA = 0.3

# base colours (linear RGB) by material class, then by IFC class where the material says nothing
_BY_MATERIAL = {"glass": (0.55, 0.75, 0.85), "metal": (0.62, 0.64, 0.68), "concrete": (0.70, 0.70, 0.68),
                "masonry": (0.66, 0.42, 0.33), "gypsum": (0.88, 0.87, 0.84), "wood": (0.60, 0.43, 0.26)}
_BY_CLASS = {"IfcWall": (0.85, 0.84, 0.80), "IfcSlab": (0.62, 0.62, 0.62), "IfcRoof": (0.55, 0.33, 0.28),
             "IfcDoor": (0.55, 0.38, 0.22), "IfcWindow": (0.55, 0.75, 0.85), "IfcColumn": (0.72, 0.72, 0.70),
             "IfcBeam": (0.72, 0.72, 0.70), "IfcStair": (0.65, 0.65, 0.62), "IfcRailing": (0.40, 0.40, 0.42),
             "IfcFurnishingElement": (0.45, 0.55, 0.70), "IfcMember": (0.45, 0.46, 0.50),
             "IfcPlate": (0.55, 0.75, 0.85)}
_DEFAULT = (0.75, 0.75, 0.75)


@dataclass(frozen=True)
class TriangleGroup:
    """The triangles of one storey's elements of one IFC class (``StandardCase`` folded in) and kind (glass
    or not): ``points`` K×3 map-frame corners, three per triangle in order; ``rgba`` its colour."""

    namespace: str  # the storey's name, or NO_STOREY
    ifc_class: str
    glass: bool
    points: np.ndarray
    rgba: tuple[float, float, float, float]

    @property
    def key(self) -> str:
        """``STOREY/CLASS`` (``/glass`` for glass): an id for the group, the same in every viewer."""
        return f"{self.namespace}/{self.ifc_class}{'/glass' if self.glass else ''}"


def base_colour(body: Body) -> tuple[float, float, float, float]:
    """The body's colour: by its material class, else its IFC class; glass at :data:`GLASS_ALPHA`."""
    rgb = _BY_MATERIAL.get(body.material_class) or _BY_CLASS.get(body.ifc_class.removesuffix("StandardCase")) or _DEFAULT
    return (*rgb, GLASS_ALPHA if body.is_glass else 1.0)


def triangle_groups(bodies: Bodies) -> list[TriangleGroup]:
    """The bodies' triangles, a group per storey (lowest first, then those on none), IFC class and kind,
    in the order each group first appears in the file. A group's colour is that of its first body."""
    names = {s.id: s.name for s in bodies.storeys}
    order = {s.id: i for i, s in enumerate(bodies.storeys)}
    grouped: dict[tuple[int, str, str, bool], list[Body]] = {}
    for body in bodies.bodies:
        rank = order.get(body.storey or "", len(order))
        key = (rank, names.get(body.storey or "", NO_STOREY), body.ifc_class.removesuffix("StandardCase"), body.is_glass)
        grouped.setdefault(key, []).append(body)
    return [TriangleGroup(name, ifc_class, glass, np.concatenate([b.verts[b.faces].reshape(-1, 3) for b in group]),
                          base_colour(group[0]))
            for (_, name, ifc_class, glass), group in sorted(grouped.items(), key=lambda item: item[0][0])]
