"""``bimnav map``: every file a robot stack or a person wants from one storey of a building."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from bimnav.app.exports import route_graph_geojson, semantic_map_json
from bimnav.app.nav2_map import write_map
from bimnav.app.preview import write_preview
from bimnav.building import Building
from bimnav.building.robot import JACKAL, RobotSpec
from bimnav.navigation import Site


def export_maps(building: Building, out_dir: Path, *, storey: str | None = None, resolution_m: float = 0.05,
                hazards: Iterable[str] = (), closed_doors: Iterable[str] = (), robot: RobotSpec = JACKAL) -> list[Path]:
    """Write the Nav2 map, keep-out and glass masks, semantic map, route graph and preview for ``robot``,
    with the rooms ``hazards`` flagged and the doors ``closed_doors`` closed; return the paths."""
    site = Site(building, robot=robot)
    for room in hazards:
        site.set_hazard(room)
    for door in closed_doors:
        site.set_door_closed(door)
    grid = site.grid(storey, resolution_m=resolution_m)
    planner = site.planner
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [
        write_map(out_dir, "map", grid.frame, grid.occupied, grid.unknown),
        write_map(out_dir, "keepout_mask", grid.frame, grid.keepout),
        write_map(out_dir, "glass_mask", grid.frame, grid.glass_zone),
    ]
    for name, document in (("semantic_map.json", semantic_map_json(planner)),
                           ("route_graph.geojson", route_graph_geojson(planner))):
        path = out_dir / name
        path.write_text(json.dumps(document, indent=1, ensure_ascii=False), encoding="utf-8")
        written.append(path)
    written.append(write_preview(out_dir / "preview.png", building, grid, hazards=sorted(site.conditions.hazards)))
    return written
