"""The room graph agrees with the grid: a route between two rooms exists exactly when the occupancy
grid (doors open, the robot's footprint inflated) joins their floors — on every shared model."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy import ndimage

from bimnav.grid import rasterize
from bimnav.navigation import Site
from bimnav.navigation.cascade import PlanningGrid
from bimnav.semantic import shortest_b_tree
from conftest import IFC_DIR

MODELS = ["demo"] + [p.name for p in sorted(IFC_DIR.glob("*.ifc"))]


def _room_islands(site: Site) -> dict[str, object]:
    graph = site.planner.map.graph  # only passable doors and openings are hyperedges on a storey
    passages = site.planner.map.passages
    island: dict[str, object] = {}
    for node in graph.nodes:
        if node not in island:  # a storey's islands, as its grid sees them: not joined by way of another storey
            reached, _ = shortest_b_tree(graph, node, weight=lambda e: None if passages[e].connector else 1.0)
            island |= {str(n): node for n in reached}
    return island


def _floor_islands(site: Site, storey: str, spaces) -> dict[str, int]:
    """Each space's free floor's grid component (the one most of it lies in); spaces with no free
    floor (a room filled by its stair) are left out."""
    grid = site.grid(storey)
    free = ~PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m).blocked
    labels, _ = ndimage.label(free, structure=np.ones((3, 3)))
    out = {}
    for space in spaces:
        inside = labels[rasterize(grid.frame, [space.footprint]) & free]
        if inside.size:
            out[space.id] = int(np.bincount(inside).argmax())
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", MODELS)
def test_a_route_exists_exactly_where_the_grid_joins_the_floors(load_real, demo_building, name):
    """The demo's LOCAL TECHNIQUE, behind a door 0.60 m wide (the Jackal needs 0.63 m), is apart on both."""
    building = demo_building if name == "demo" else load_real(name)
    if not building.spaces:
        pytest.skip(f"{name} has no IfcSpace: no room graph to compare")  # the catalog says which
    site = Site(building)
    rooms = _room_islands(site)
    disagree = []
    for storey in building.storeys:
        spaces = list(building.spaces_on(storey.id))
        floors = _floor_islands(site, storey.id, spaces) if spaces else {}
        for a, b in itertools.combinations(floors, 2):
            if (rooms[a] == rooms[b]) != (floors[a] == floors[b]):
                disagree.append((building.space(a).label, building.space(b).label, rooms[a] == rooms[b]))
    assert not disagree, f"{len(disagree)} pairs disagree (room route?) e.g. {disagree[:5]}"
