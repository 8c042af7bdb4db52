"""``bimnav map``: every file a robot stack or a person wants from one storey of a building (or from
each, one folder per storey)."""

from __future__ import annotations

import json
import re
from collections.abc import Iterable
from pathlib import Path

from bimnav.app.exports.exports import route_graph_geojson, semantic_map_json
from bimnav.app.exports.nav2_map import write_map
from bimnav.app.exports.preview import write_preview
from bimnav.building import Building
from bimnav.building.robot_spec import JACKAL, RobotSpec
from bimnav.grid.frame import RESOLUTION_M
from bimnav.navigation import Site


def export_maps(building: Building, out_dir: Path, *, storey: str | None = None, resolution_m: float = RESOLUTION_M,
                hazards: Iterable[str] = (), closed_doors: Iterable[str] = (), robot: RobotSpec = JACKAL,
                all_storeys: bool = False) -> list[Path]:
    """Write the Nav2 map, keep-out and glass masks, semantic map, route graph and preview of a storey for
    ``robot``, with the rooms ``hazards`` flagged and the doors ``closed_doors`` closed; return the paths.
    With ``all_storeys``, each storey that has rooms or walls gets them in a folder of its own, named after
    it. Beside them, the whole building's semantic map and route graph (``building_*``)."""
    site = Site(building, robot=robot)
    for room in hazards:
        site.set_hazard(room)
    for door in closed_doors:
        site.set_door_closed(door)
    written = _export_building(site, out_dir)
    if not all_storeys:
        return _export_storey(site, out_dir, storey, resolution_m) + written
    mapped = {s.storey for s in building.spaces} | {w.storey for w in building.walls}
    taken: set[str] = set()
    for level in sorted((s for s in building.storeys if s.id in mapped), key=lambda s: s.elevation_m):
        name = re.sub(r"[^\w.+-]+", "_", level.name).strip("_.") or level.id
        folder, n = name, 1
        while folder in taken:  # two storeys of one name
            n += 1
            folder = f"{name}-{n}"
        taken.add(folder)
        written += _export_storey(site, out_dir / folder, level.id, resolution_m)
    return written


def _export_storey(site: Site, out_dir: Path, storey: str | None, resolution_m: float) -> list[Path]:
    building = site.building
    grid = site.grid(storey, resolution_m=resolution_m)
    planner = site.planner
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [
        write_map(out_dir, "map", grid.frame, grid.occupied, grid.unknown),
        write_map(out_dir, "keepout_mask", grid.frame, grid.keepout),
        write_map(out_dir, "glass_mask", grid.frame, grid.glass_zone),
    ]
    written += _write_json(out_dir, {"semantic_map.json": semantic_map_json(planner, grid.storey),
                                     "route_graph.geojson": route_graph_geojson(planner, grid.storey)})
    written.append(write_preview(out_dir / "preview.png", building, grid, hazards=sorted(site.conditions.hazards)))
    return written


def _export_building(site: Site, out_dir: Path) -> list[Path]:
    """The whole building's semantic map and route graph, every storey's rooms on them, beside the storeys'."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return _write_json(out_dir, {"building_semantic_map.json": semantic_map_json(site.planner),
                                 "building_route_graph.geojson": route_graph_geojson(site.planner)})


def _write_json(out_dir: Path, documents: dict[str, dict]) -> list[Path]:
    written = []
    for name, document in documents.items():
        path = out_dir / name
        path.write_text(json.dumps(document, indent=1, ensure_ascii=False), encoding="utf-8")
        written.append(path)
    return written
