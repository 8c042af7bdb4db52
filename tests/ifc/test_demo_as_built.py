"""``bimnav demo-building DESIGN.ifc --as-built ASBUILT.ifc``: the as-built variant differs from the design
by exactly what the layout says (a wall not built, an extra partition, pallets against a door and in a
corridor), keeps every other element under its GlobalId, and one difference is on the design's route
from CORRIDOR OUEST to CORRIDOR EST."""

from __future__ import annotations

import pytest

from bimnav.building import demo as layout
from bimnav.ifc import load_building
from bimnav.navigation import Site
from conftest import bimnav_cli


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    where = tmp_path_factory.mktemp("as-built")
    out = bimnav_cli("demo-building", where / "design.ifc", "--as-built", where / "asbuilt.ifc")
    assert out.returncode == 0, out.stderr
    return load_building(where / "design.ifc"), load_building(where / "asbuilt.ifc")


def test_the_as_built_walls_differ_by_the_wall_not_built_and_the_extra_partition(both):
    design, as_built = both
    walls = {w.id: w.name for w in design.walls}
    built = {w.id: w.name for w in as_built.walls}
    assert sorted(walls[i] for i in set(walls) - set(built)) == [layout.AS_BUILT_NOT_BUILT]
    assert sorted(built[i] for i in set(built) - set(walls)) == [w.name for w in layout.AS_BUILT_EXTRA_WALLS]
    assert {s.id for s in design.spaces} == {s.id for s in as_built.spaces}
    assert {d.id for d in design.doors} == {d.id for d in as_built.doors}


def test_the_as_built_site_has_the_pallets_and_the_design_does_not(both):
    design, as_built = both
    pallets = {b.name for b in layout.AS_BUILT_BOXES}
    assert pallets <= {b.name for b in as_built.scenario.boxes}
    assert not pallets & {b.name for b in design.scenario.boxes}
    door = as_built.door(layout.AS_BUILT_BLOCKED_DOOR)
    against = next(b for b in as_built.scenario.boxes if b.name == "PALLETS-D04")
    assert abs(against.centre[0] - door.centre[0]) < 1.5 and abs(against.centre[1] - door.centre[1]) < 0.5


def test_the_design_route_from_corridor_ouest_to_corridor_est_meets_a_difference(both):
    design, as_built = both
    site = Site(design)
    route = site.planner.route(design.space("CORRIDOR OUEST").id, design.space("CORRIDOR EST").id)
    assert "HALL CENTRAL" in {design.space(r).long_name for r in route.rooms}
    planned, built = site.grid(), Site(as_built).grid()
    assert planned.frame == built.frame  # the twin of the as-built floor lines up with the design's map
    partition = planned.frame.to_cell(22.0, 10.5)  # the extra partition, in the hall's middle
    assert not planned.occupied[partition] and built.occupied[partition]
    gone = planned.frame.to_cell(18.0, 17.0)  # the partition not built
    assert planned.occupied[gone] and not built.occupied[gone]
