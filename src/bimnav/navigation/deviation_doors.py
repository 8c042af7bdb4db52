"""The third check of the deviation finder: a door found closed or blocked.

Newly seen elements across half a door's width or more, within its wall's thickness, are the door leaf
(closed); elements before the door that leave the robot no way through it, on the grid round the door
inflated by the robot's radius, block it — where the design let it through. A 2-D lidar sees the faces
of a stack turned to it: the floor near an element that no beam has seen empty counts as more of it
(given the element finder's evidence), so that pallets seen from one side still close the way. The
confidence is how far the elements' evidence goes past the least that makes an element.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from shapely import wkt
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from bimnav.building import Door
from bimnav.grid import OccupancyGrid, door_opening, rasterize
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_record import DOOR_BLOCKED, DOOR_CLOSED, Deviation
from bimnav.navigation.deviation_shapes import element_evidence, element_words, sureness
from bimnav.navigation.element_finder import ElementFinder
from bimnav.navigation.site import Site


class DoorCheck:
    """Judges the doors of ``grid``'s storey open as designed on ``bim`` (the model's occupied cells), with
    what ``evidence`` (None: none) has seen empty."""

    def __init__(self, site: Site, grid: OccupancyGrid, bim: np.ndarray, config: DeviationConfig,
                 evidence: ElementFinder | None = None):
        self.site, self.grid, self.config, self.evidence = site, grid, config, evidence
        self._bim = bim
        self._blocked = bim | grid.unknown
        self._baseline: dict[str, bool] = {}  # whether the robot could pass each door as designed

    def deviations(self, elements: list[dict]) -> list[Deviation]:
        """The doors ``elements`` (newly seen, on this storey) close or block."""
        if not elements:
            return []
        shapes = [wkt.loads(e["footprint_wkt"]) for e in elements]
        found_cells = rasterize(self.grid.frame, shapes)
        out = []
        for door in self.site.building.doors:
            if door.id not in self.grid.door_cells or self._bim[self.grid.door_cells[door.id]].any():
                continue  # not on this storey's grid, or closed by hand or impassable as designed
            reach = door.width_m / 2 + self.config.door_reach_m
            cx, cy = door.centre
            near = [i for i, s in enumerate(shapes) if s.intersects(box(cx - reach, cy - reach, cx + reach, cy + reach))]
            if not near:
                continue
            kind = self._kind(door, [shapes[i] for i in near], reach, found_cells)
            if kind is not None:
                out.append(self._deviation(door, kind, [elements[i] for i in near], [shapes[i] for i in near]))
        return out

    def _kind(self, door: Door, shapes: list, reach: float, found_cells: np.ndarray) -> str | None:
        """Closed, blocked, or neither (None) by what stands near ``door``."""
        if _leaf_share(door, shapes) >= self.config.min_leaf_share:
            return DOOR_CLOSED
        radius_cells = self.site.robot.inscribed_radius_m / self.grid.frame.resolution_m
        if door.id not in self._baseline:
            self._baseline[door.id] = self._passable(door, reach, None, radius_cells)
        if not self._baseline[door.id] or self._passable(door, reach, found_cells, radius_cells):
            return None
        return DOOR_BLOCKED

    def _deviation(self, door: Door, kind: str, group: list[dict], shapes: list) -> Deviation:
        how = ("something stands across its opening (returns in the doorway)" if kind == DOOR_CLOSED
               else "what stands before it leaves the robot no way through")
        summary = f"{door.name or door.id}: {how}; " + element_words(group)
        x, y = door.centre
        return Deviation(f"{kind}:{door.id}", kind, self.grid.storey, door.id, (door.id, *door.spaces),
                         unary_union([door_opening(door), *shapes]).wkt, x, y, sureness(group, self.config),
                         element_evidence(group), min(e["first_s"] for e in group), max(e["last_s"] for e in group),
                         summary)

    def _passable(self, door: Door, reach: float, found: np.ndarray | None, radius_cells: float) -> bool:
        """Whether the robot can go through ``door`` on the grid round it (with ``found`` blocked too)."""
        frame = self.grid.frame
        cx, cy = door.centre
        r0, c0 = frame.to_cell(cx - reach, cy - reach)
        r1, c1 = frame.to_cell(cx + reach, cy + reach)
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1 + 1, frame.rows), min(c1 + 1, frame.cols)
        blocked = self._blocked[r0:r1, c0:c1].copy()
        if found is not None:
            near = found[r0:r1, c0:c1]
            if self.evidence is not None and near.any():
                reach_cells = self.config.hidden_reach_m / frame.resolution_m
                near = near | (self.evidence.unseen((slice(r0, r1), slice(c0, c1)))
                               & (ndimage.distance_transform_edt(~near) <= reach_cells))
            blocked |= near
        fits = ndimage.distance_transform_edt(~blocked) > radius_cells
        labels, _ = ndimage.label(fits)
        rows, cols = np.mgrid[r0:r1, c0:c1]
        side = ((frame.origin_x_m + (cols + 0.5) * frame.resolution_m - cx) * door.normal[0]
                + (frame.origin_y_m + (rows + 0.5) * frame.resolution_m - cy) * door.normal[1])
        clear_m = door.wall_thickness_m / 2 + 0.3
        door_rows, door_cols = self.grid.door_cells[door.id]
        inside = (door_rows >= r0) & (door_rows < r1) & (door_cols >= c0) & (door_cols < c1)
        through = set(np.unique(labels[door_rows[inside] - r0, door_cols[inside] - c0])) - {0}
        ahead = set(np.unique(labels[(side >= clear_m) & fits]))
        behind = set(np.unique(labels[(side <= -clear_m) & fits]))
        return bool(through & ahead & behind)


def _leaf_share(door: Door, shapes) -> float:
    """The share of the door's width that ``shapes`` cover within its leaf zone (a closed leaf spans it;
    returns from a jamb that the pose estimate's error puts in the doorway do not)."""
    inside = unary_union([s.intersection(_leaf_zone(door)) for s in shapes])
    if inside.is_empty:
        return 0.0
    nx, ny = door.normal
    along = np.asarray([c for part in getattr(inside, "geoms", [inside]) if hasattr(part, "exterior")
                        for c in part.exterior.coords]) @ np.array([ny, -nx])
    return float((along.max() - along.min()) / door.width_m) if len(along) else 0.0


def _leaf_zone(door: Door):
    """Where a closed leaf stands: the opening within the wall's thickness and a cell (what stands just
    before the door, with the pose estimate's error, blocks it rather than closes it)."""
    cx, cy = door.centre
    nx, ny = door.normal
    half_w, half_d = door.width_m / 2, door.wall_thickness_m / 2 + 0.05
    ax, ay = ny, -nx
    return Polygon([(cx + sa * ax * half_w + sn * nx * half_d, cy + sa * ay * half_w + sn * ny * half_d)
                    for sa, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
