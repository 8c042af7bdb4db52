"""Footprint helpers against exact areas: unions of grid-aligned boxes counted cell by cell."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import GeometryCollection, LineString, MultiPolygon, Point, Polygon, box

from bimnav.geometry.polygons import WallHole, as_polygon, polygon_parts, polygon_to_coords, section_of_mesh, union_footprints


def _random_boxes(rng, n):
    boxes = []
    for _ in range(n):
        x0, y0 = (int(v) for v in rng.integers(0, 12, size=2))
        w, h = (int(v) for v in rng.integers(1, 5, size=2))
        boxes.append((x0, y0, x0 + w, y0 + h))
    return boxes


def _cells(boxes):
    """The unit cells the boxes cover: the union's exact area, and its 4-connected parts."""
    covered = np.zeros((20, 20), dtype=bool)
    for x0, y0, x1, y1 in boxes:
        covered[x0:x1, y0:y1] = True
    return covered


def _parts(covered):
    seen, parts = np.zeros_like(covered), 0
    for start in zip(*np.nonzero(covered)):
        if seen[start]:
            continue
        parts += 1
        stack = [start]
        while stack:
            i, j = stack.pop()
            if not (0 <= i < 20 and 0 <= j < 20) or seen[i, j] or not covered[i, j]:
                continue
            seen[i, j] = True
            stack += [(i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)]
    return parts


@pytest.mark.parametrize("seed", range(6))
def test_the_union_of_boxes_covers_exactly_the_cells_they_cover(seed):
    rng = np.random.default_rng(seed)
    boxes = _random_boxes(rng, int(rng.integers(2, 9)))
    union = union_footprints([box(*b) for b in boxes])
    covered = _cells(boxes)
    assert union.is_valid and union.area == pytest.approx(covered.sum())
    # boxes meeting only at a corner stay apart in shapely and in the 4-connected count alike
    assert len(polygon_parts(union)) == _parts(covered)


def test_a_self_crossing_outline_is_repaired_into_its_two_triangles():
    bowtie = Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])  # crosses itself at (1, 1)
    assert not bowtie.is_valid
    union = union_footprints([bowtie])
    assert union.is_valid and union.area == pytest.approx(2.0)  # two triangles of 1 m² each
    assert len(polygon_parts(union)) == 2


def test_nothing_or_only_empties_unite_into_an_empty_polygon():
    for given in ([], [None], [Polygon()], [None, Polygon()]):
        union = union_footprints(given)
        assert isinstance(union, Polygon) and union.is_empty


def test_only_the_areal_part_of_a_mixed_geometry_is_kept():
    square, far = box(0, 0, 1, 1), box(5, 5, 7, 6)
    mixed = GeometryCollection([square, LineString([(0, 0), (3, 3)]), Point(9, 9), MultiPolygon([far])])
    kept = as_polygon(mixed)
    assert isinstance(kept, MultiPolygon) and kept.area == pytest.approx(3.0)
    assert as_polygon(GeometryCollection([square, Point(4, 4)])).equals(square)
    assert as_polygon(GeometryCollection([LineString([(0, 0), (1, 1)])])).is_empty
    assert as_polygon(square) is square


def test_coordinates_are_each_part_s_exterior_rounded_to_a_tenth_of_a_millimetre():
    footprint = MultiPolygon([box(0, 0, 1, 1), box(2.123456, 0, 3, 1)])
    rings = polygon_to_coords(footprint)
    assert len(rings) == 2 and rings[0][0] == rings[0][-1]
    assert {x for x, _ in rings[1]} == {2.1235, 3.0}
    assert sorted(rings[0][:-1]) == [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
    assert polygon_to_coords(Polygon()) == []


def test_the_parts_of_a_footprint():
    assert polygon_parts(Polygon()) == []
    assert polygon_parts(box(0, 0, 1, 1)) == [box(0, 0, 1, 1)]
    assert len(polygon_parts(MultiPolygon([box(0, 0, 1, 1), box(3, 3, 4, 4)]))) == 2


def _slanted_hole(z0: float, z1: float) -> np.ndarray:
    """The closed mesh (12 triangles) of an opening that follows a ramp: at height z it runs from
    x = z + 1 to x = z + 2, through a wall from y = -0.05 to 0.25."""
    profile = [(z0 + 1, z0), (z0 + 2, z0), (z1 + 2, z1), (z1 + 1, z1)]  # x, z: counter-clockwise
    verts = np.array([(x, y, z) for y in (-0.05, 0.25) for x, z in profile])
    faces = [(0, 1, 2), (0, 2, 3), (4, 6, 5), (4, 7, 6)]
    faces += [(i, (i + 1) % 4, (i + 1) % 4 + 4) for i in range(4)] + [(i, (i + 1) % 4 + 4, i + 4) for i in range(4)]
    return verts[np.array(faces)]


def test_a_hole_is_cut_at_a_height_where_it_is_not_its_plan():
    """Oracle: the slanted opening's section at height z is x from z + 1 to z + 2 (its plan, x 1.5 to 4.5,
    would cut three times as much)."""
    triangles = _slanted_hole(0.5, 2.5)
    hole = WallHole(box(1.5, -0.05, 4.5, 0.25), 0.5, 2.5, tuple(triangles.ravel().tolist()))
    for z in (0.6, 1.0, 1.7, 2.4):
        cut = hole.section(z)
        assert cut.symmetric_difference(box(z + 1, -0.05, z + 2, 0.25)).area < 1e-9, z
        assert section_of_mesh(triangles, z).equals(cut)
    assert hole.section(0.4).is_empty and hole.section(2.6).is_empty
    assert WallHole(box(0, 0, 1, 1), 0.0, 1.0).section(0.5).equals(box(0, 0, 1, 1))
