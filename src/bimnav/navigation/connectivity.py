"""Which rooms join: the room graph's islands, and where the occupancy grid disagrees, with the reason.

The room planner finds a route only through doors and openings; the metric planner drives wherever the
grid (doors open, the robot's footprint inflated) leaves free floor. The two should agree on every pair
of spaces of a storey. Where they do not, a person has to know which spaces and why: a door the grid
does not open, or a way on the grid that no door or opening of the model marks.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

import numpy as np
from scipy import ndimage

from bimnav.building import Space
from bimnav.grid import rasterize
from bimnav.navigation.cascade import PlanningGrid
from bimnav.navigation.islands import Connectivity, Disagreement, Island
from bimnav.navigation.site import Site

__all__ = ["Connectivity", "Disagreement", "Island", "connectivity", "floor_components"]


def connectivity(site: Site) -> Connectivity:
    """The islands of ``site``'s room graph on each storey, and each disagreement with its grids."""
    building = site.building
    semantic = site.planner.map
    joins = [(p.tail, p.head, p.door) for p in semantic.passages.values()]
    islands: list[Island] = []
    disagreements: list[Disagreement] = []
    closed_off: list[str] = []
    for storey in building.storeys:
        spaces = list(building.spaces_on(storey.id))
        if not spaces:
            continue
        floors = floor_components(site, storey.id, spaces)
        closed_off += [s.id for s in spaces if s.id not in floors]
        ids = {s.id for s in spaces}
        on_storey = [(a, b, door) for a, b, door in joins if a in ids and b in ids]
        groups = _components(ids, ((a, b) for a, b, _ in on_storey))
        area = {s.id: s.area_m2 for s in spaces}
        for group in sorted(groups, key=lambda g: (-sum(area[s] for s in g), min(g))):
            mine = {floors[s] for s in group if s in floors}
            others = {floors[s] for other in groups if other is not group for s in other if s in floors}
            islands.append(Island(storey.id, tuple(sorted(group, key=lambda s: (-area[s], s))), not (mine & others)))
        for a, b, door in sorted(set(on_storey)):
            if a < b and a in floors and b in floors and floors[a] != floors[b]:
                disagreements.append(Disagreement(
                    storey.id, (a, b), door,
                    "the passage joins them, the grid does not: its opening does not reach through the wall "
                    "on the map, or the robot's footprint does not fit through it"))
        disagreements += _grid_only(storey.id, groups, floors, {s.id: s for s in spaces})
    return Connectivity(tuple(islands), tuple(disagreements), tuple(closed_off), dict(semantic.impassable),
                        dict(semantic.unclimbable))


def floor_components(site: Site, storey: str, spaces: list[Space]) -> dict[str, int]:
    """Each space's free floor's component on the storey's grid (the one most of it lies in)."""
    grid = site.grid(storey)
    free = ~PlanningGrid.from_grid(grid, radius_m=site.robot.inscribed_radius_m).blocked
    labels, _ = ndimage.label(free, structure=np.ones((3, 3)))
    out = {}
    for space in spaces:
        inside = labels[rasterize(grid.frame, [space.footprint]) & free]
        if inside.size:
            out[space.id] = int(np.bincount(inside).argmax())
    return out


def _grid_only(storey: str, groups: list[set[str]], floors: dict[str, int],
               spaces: dict[str, Space]) -> list[Disagreement]:
    """Islands the grid joins although no passage does: named by their two nearest spaces."""
    out = []
    for i, first in enumerate(groups):
        for second in groups[i + 1:]:
            shared = {floors[s] for s in first if s in floors} & {floors[s] for s in second if s in floors}
            if not shared:
                continue
            pairs = [(a, b) for a in first for b in second if floors.get(a) in shared and floors.get(b) in shared]
            a, b = min(pairs, key=lambda p: (spaces[p[0]].footprint.distance(spaces[p[1]].footprint), min(p), max(p)))
            out.append(Disagreement(storey, tuple(sorted((a, b))), None,  # type: ignore[arg-type]
                                    "the grid joins them, no door or opening does: a way the model does not "
                                    "mark (a gap in a wall, a passage too narrow to be found, overlapping spaces)"))
    return out


def _components(nodes: Iterable[str], links: Iterable[tuple[str, str]]) -> list[set[str]]:
    parent = {n: n for n in nodes}

    def root(n: str) -> str:
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for a, b in links:
        parent[root(a)] = root(b)
    groups: dict[str, set[str]] = defaultdict(set)
    for n in parent:
        groups[root(n)].add(n)
    return list(groups.values())
