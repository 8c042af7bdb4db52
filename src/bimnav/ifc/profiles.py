"""The plain geometry of IFC entities, read without the geometry kernel: axis placements as 4×4 matrices,
a mapped item's transformation, and the rings of a profile or a polyline.

Attributes are read by their place in the entity (``get_argument``), which IFC2X3, IFC4 and IFC4X3 all
keep the same for these entities: a third of the time of reading them by name, for the tens of thousands
of points and placements of a big model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import ifcopenshell
import numpy as np

Entity = ifcopenshell.entity_instance


def axis2placement(placement: Entity | None, scale: float) -> np.ndarray:
    """An IfcAxis2Placement2D/3D as a 4×4 matrix, its translation times ``scale`` (file units to metres).

    >>> axis2placement(None, 1.0)[:3, 3].tolist()
    [0.0, 0.0, 0.0]
    """
    # Plain floats, not numpy, for the axes: thousands of tiny 3-vectors per file, where numpy's call
    # overhead dominated the import.
    matrix = np.eye(4)
    if placement is None:
        return matrix
    arg = placement.get_argument
    location = tuple(arg(0).get_argument(0)) + (0.0, 0.0)  # Location.Coordinates
    if placement.is_a() == "IfcAxis2Placement2D":
        ref2 = arg(1)  # RefDirection
        x = unit(ref2.get_argument(0)[:2] if ref2 is not None else (1.0, 0.0))
        matrix[:2, 0] = x[:2]
        matrix[:2, 1] = (-x[1], x[0])
        matrix[:2, 3] = location[:2]
    else:
        axis, ref3 = arg(1), arg(2)  # Axis, RefDirection
        z = unit(axis.get_argument(0) if axis is not None else (0.0, 0.0, 1.0))
        ref = unit(ref3.get_argument(0) if ref3 is not None else (1.0, 0.0, 0.0))
        d = ref[0] * z[0] + ref[1] * z[1] + ref[2] * z[2]
        x = (ref[0] - d * z[0], ref[1] - d * z[1], ref[2] - d * z[2])
        if math.hypot(*x) < 1e-9:  # a RefDirection along the axis: IFC's default x instead
            ref = (1.0, 0.0, 0.0) if abs(z[0]) < 0.9 else (0.0, 1.0, 0.0)
            d = ref[0] * z[0] + ref[1] * z[1] + ref[2] * z[2]
            x = (ref[0] - d * z[0], ref[1] - d * z[1], ref[2] - d * z[2])
        x = unit(x)
        y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
        matrix[:3, :3] = np.array((x, y, z)).T
        matrix[:3, 3] = location[:3]
    matrix[:3, 3] *= scale
    return matrix


def mapping_target(operator: Entity, scale: float) -> np.ndarray | None:
    """A mapped item's IfcCartesianTransformationOperator3D as a 4×4 matrix (translation in metres), or
    None for what this reading leaves to the kernel: given axes, a scale other than 1, a 2-D operator."""
    if operator.is_a() != "IfcCartesianTransformationOperator3D":
        return None
    axis1, axis2, origin, factor, axis3 = (operator.get_argument(i) for i in range(5))
    if axis1 is not None or axis2 is not None or axis3 is not None or factor not in (None, 1.0):
        return None
    matrix = np.eye(4)
    matrix[:3, 3] = (tuple(origin.get_argument(0)) + (0.0, 0.0))[:3]
    matrix[:3, 3] *= scale
    return matrix


def unit(vector: Sequence[float]) -> tuple[float, float, float]:
    """A 2- or 3-vector scaled to length one, as three floats.

    >>> unit((3.0, 4.0))
    (0.6, 0.8, 0.0)
    """
    v = (tuple(vector) + (0.0, 0.0, 0.0))[:3]
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / norm, v[1] / norm, v[2] / norm)


def profile_rings(profile: Entity) -> list[np.ndarray] | None:
    """Outer ring then inner rings of a profile, in profile coordinates (file units); None for a kind
    read by the kernel only (arcs, parametric shapes other than rectangles and circles)."""
    kind = profile.is_a()
    if kind == "IfcRectangleProfileDef":
        hx, hy = profile.XDim / 2.0, profile.YDim / 2.0
        corners = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return [_place_2d(corners, profile.Position)]
    if kind == "IfcCircleProfileDef":
        angles = np.linspace(0.0, 2.0 * np.pi, 32, endpoint=False)
        circle = profile.Radius * np.column_stack([np.cos(angles), np.sin(angles)])
        return [_place_2d(circle, profile.Position)]
    if kind in ("IfcArbitraryClosedProfileDef", "IfcArbitraryProfileDefWithVoids"):
        curves = [profile.OuterCurve, *(getattr(profile, "InnerCurves", None) or ())]
        rings = [curve_points(c) for c in curves]
        closed = [r for r in rings if r is not None]
        return closed if len(closed) == len(rings) else None
    return None


def _place_2d(points: np.ndarray, position: Entity | None) -> np.ndarray:
    matrix = axis2placement(position, 1.0)
    return points @ matrix[:2, :2].T + matrix[:2, 3]


def curve_points(curve: Entity) -> np.ndarray | None:
    """The 2-D vertices of an IfcPolyline or an IfcIndexedPolyCurve of straight segments (file units)."""
    kind = curve.is_a()
    if kind == "IfcPolyline":
        return np.array([p.get_argument(0)[:2] for p in curve.get_argument(0)], dtype=float)
    if kind == "IfcIndexedPolyCurve":
        coords = np.asarray(curve.Points.CoordList, dtype=float)[:, :2]
        segments = curve.Segments
        if segments is None:
            return coords
        if not all(s.is_a("IfcLineIndex") for s in segments):
            return None  # arcs: leave them to the kernel
        indices = [i for s in segments for i in s.wrappedValue]
        return coords[np.asarray(indices, dtype=int) - 1]
    return None
