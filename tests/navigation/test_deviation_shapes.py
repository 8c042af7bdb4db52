"""The shapes of the deviation checks: a footprint's long axis and width on rectangles of known size,
elements joined into objects against a brute-force transitive closure, and the sureness of evidence."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import box

from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_shapes import (
    axis,
    doubles_a_wall,
    element_evidence,
    groups,
    sureness,
    wall_axes,
    width,
)


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 90.0, 135.0])
def test_the_long_axis_and_width_of_a_rotated_rectangle_are_its_sides(angle_deg):
    shape = affinity.rotate(box(1.0, 1.0, 4.0, 1.2), angle_deg, origin=(2.5, 1.1))
    (x0, y0), u, length = axis(shape)
    assert length == pytest.approx(3.0) and width(shape, u) == pytest.approx(0.2)
    assert abs(math.sin(math.atan2(u[1], u[0]) - math.radians(angle_deg))) < 1e-9
    # the start is one end of the axis through the middle: half the length from the centre
    assert math.dist((x0, y0), (2.5, 1.1)) == pytest.approx(1.5)


def element(id_: str, shape, scans: int = 8, poses: int = 3) -> dict:
    return {"id": id_, "footprint_wkt": shape.wkt, "scans": scans, "poses": poses, "points": 10 * scans,
            "first_s": 1.0, "last_s": 2.0}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_elements_within_the_gap_of_one_another_are_one_object_transitively(seed):
    rng = np.random.default_rng(seed)
    shapes = [box(x, y, x + 0.3, y + 0.3) for x, y in rng.uniform(0, 6, size=(25, 2))]
    elements = [element(f"N{i}", s) for i, s in enumerate(shapes)]
    gap = 0.35
    # the oracle: grow each group until no outside element is within the gap of it
    todo, expected = set(range(len(shapes))), []
    while todo:
        group, grew = {todo.pop()}, True
        while grew:
            near = {j for j in todo if any(shapes[i].distance(shapes[j]) <= gap for i in group)}
            grew = bool(near)
            group |= near
            todo -= near
        expected.append(frozenset(f"N{i}" for i in group))
    assert {frozenset(e["id"] for e in g) for g in groups(elements, gap)} == set(expected)


def test_the_evidence_and_sureness_of_a_group_come_from_its_strongest_element():
    group = [element("N2", box(0, 0, 1, 0.1), scans=4, poses=6), element("N1", box(1.1, 0, 2, 0.1), scans=16, poses=3)]
    config = DeviationConfig(sure_scans=16, sure_poses=6)
    assert sureness(group, config) == pytest.approx(max(4 / 16 * 1.0, 1.0 * 3 / 6))
    evidence = element_evidence(group)
    assert (evidence["elements"], evidence["scans"], evidence["robot_poses"], evidence["returns"]) == (
        ["N1", "N2"], 16, 6, 200)
    assert len(evidence["points"]) == 8  # the corners of both


def test_a_thin_strip_along_a_wall_close_by_doubles_it_and_one_across_or_far_does_not():
    wall = box(0.0, 12.925, 26.0, 13.075)  # a 15 cm partition along x, its face at y = 12.925
    walls = [(wall, 0.0)]
    strip = box(22.35, 12.65, 23.8, 12.7)  # returns off the face by the pose estimate's error
    assert doubles_a_wall(strip, (1.0, 0.0), walls, 0.4)
    across = box(22.0, 8.3, 22.05, 12.7)  # a partition standing against the wall, at right angles to it
    assert not doubles_a_wall(across, (0.0, 1.0), walls, 0.4)
    far = box(10.0, 11.7, 11.2, 11.75)  # a pallet's face, a metre before the wall
    assert not doubles_a_wall(far, (1.0, 0.0), walls, 0.4)
    (_, along), (_, upright) = wall_axes([SimpleNamespace(footprint=wall),
                                          SimpleNamespace(footprint=affinity.rotate(wall, 90.0))])
    assert abs(math.sin(along)) < 1e-9 and abs(math.cos(upright)) < 1e-9
