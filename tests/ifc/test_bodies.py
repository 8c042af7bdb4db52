"""The 3-D bodies of a model's elements: what the glTF and Gazebo exports draw."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.errors import UnknownRoomError
from bimnav.ifc.bodies import read_bodies


@pytest.fixture(scope="module")
def demo_bodies(demo_ifc):
    return read_bodies(demo_ifc)


def test_every_wall_has_its_prism_as_body(demo_bodies, demo_building):
    """Oracle: the import's walls, read from their extrusion profiles without the geometry kernel."""
    bodies = {b.id: b for b in demo_bodies.bodies}
    assert demo_building.walls
    for wall in demo_building.walls:
        body = bodies[wall.id]
        x0, y0, x1, y1 = wall.footprint.bounds
        low, high = body.verts.min(axis=0), body.verts.max(axis=0)
        np.testing.assert_allclose(low, [x0, y0, wall.z_min_m], atol=1e-3)
        np.testing.assert_allclose(high, [x1, y1, wall.z_max_m], atol=1e-3)
        assert body.storey == wall.storey


def test_no_spaces_nor_openings_and_doors_known(demo_bodies, demo_building):
    classes = {b.ifc_class for b in demo_bodies.bodies}
    assert not {c for c in classes if c in ("IfcSpace", "IfcOpeningElement")}
    door_ids = {d.id for d in demo_building.doors}
    assert door_ids <= {b.id for b in demo_bodies.bodies if b.is_door}


def test_glass_from_the_import(demo_bodies, demo_building):
    glass = {w.id for w in demo_building.walls if w.is_glass}
    assert glass, "the demo building has glass walls"
    assert glass == {b.id for b in demo_bodies.bodies if b.is_glass and b.id in {w.id for w in demo_building.walls}}


def test_one_storey(demo_ifc, demo_building):
    storey = demo_building.storeys[0]
    one = read_bodies(demo_ifc, storey=storey.name)
    assert one.storeys == (storey,)
    assert one.bodies and all(b.storey == storey.id for b in one.bodies)
    with pytest.raises(UnknownRoomError, match=r"no storey called 'Attic'.*it has: "):
        read_bodies(demo_ifc, storey="Attic")


def _volume(verts: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (verts[faces[:, i]] for i in range(3))
    return abs(float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0)


def test_openings_cut_the_doorways(demo_ifc, demo_building):
    """With ``openings`` a door's host wall loses its doors' openings: width × wall thickness × height each."""
    door = next(d for d in demo_building.doors if d.host_wall)
    hosted = [d for d in demo_building.doors if d.host_wall == door.host_wall]
    closed = {b.id: b for b in read_bodies(demo_ifc).bodies}[door.host_wall]
    cut = {b.id: b for b in read_bodies(demo_ifc, openings=True).bodies}[door.host_wall]
    lost = _volume(closed.verts, closed.faces) - _volume(cut.verts, cut.faces)
    expected = sum(d.width_m * d.wall_thickness_m * d.height_m for d in hosted)
    assert lost == pytest.approx(expected, rel=0.02)
