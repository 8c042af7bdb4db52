"""The second check of the deviation finder: a partition the model lacks.

Newly seen elements (:mod:`bimnav.navigation.element_finder`) lying within a hand's breadth of one
another are one object (the lidar sees a partition's two faces as two); one long and thin enough is a
partition, unless it runs along a BIM wall close by (that wall, where the pose estimate's drift put
its returns). Its confidence is how far its elements' evidence goes past the least that makes an element.
"""

from __future__ import annotations

import numpy as np
from shapely import wkt
from shapely.geometry import Point
from shapely.ops import unary_union

from bimnav.building import Wall
from bimnav.grid import OccupancyGrid
from bimnav.navigation.deviation_config import DeviationConfig
from bimnav.navigation.deviation_record import EXTRA_PARTITION, Deviation
from bimnav.navigation.deviation_shapes import (
    axis,
    doubles_a_wall,
    element_evidence,
    element_words,
    groups,
    sureness,
    width,
)
from bimnav.navigation.site import Site


class PartitionCheck:
    """Finds partitions among the newly seen elements of ``grid``'s storey; ``walls`` and their
    directions ``axis_rad`` are the model's, whose doubles are no partition."""

    def __init__(self, site: Site, grid: OccupancyGrid, walls: list[Wall], axis_rad: np.ndarray,
                 config: DeviationConfig):
        self.site, self.grid, self.config = site, grid, config
        self.walls, self.axis_rad = walls, axis_rad

    def deviations(self, elements: list[dict], leaves: set[str]) -> dict[str, Deviation]:
        """The partitions among ``elements`` (newly seen, on this storey), by deviation id; those that
        stand across a doorway (``leaves``: the door, closed) are none."""
        found: dict[str, Deviation] = {}
        for group in groups(elements, self.config.merge_gap_m):
            partition = self._partition(group) if not leaves & {e["id"] for e in group} else None
            if partition is not None:
                found[partition.id] = partition
        return found

    def _partition(self, group: list[dict]) -> Deviation | None:
        c = self.config
        shape = unary_union([wkt.loads(e["footprint_wkt"]) for e in group])
        _, u, length = axis(shape)
        if length < c.partition_min_length_m or width(shape, u) > c.partition_max_width_m:
            return None
        outline = shape.minimum_rotated_rectangle
        if self._doubles_a_wall(outline, u):
            return None
        centre = outline.centroid
        spaces = tuple(s.id for s in self.site.building.spaces_on(self.grid.storey)
                       if not s.derived and s.footprint.intersects(outline))
        walls = tuple(w.id for w in self.site.building.walls if w.storey == self.grid.storey
                      and w.footprint.distance(outline) < c.merge_gap_m)
        summary = (f"a partition {length:.2f} m long{self._room_label(centre)} stands where the model has free "
                   "floor: " + element_words(group))
        ids = sorted(e["id"] for e in group)
        return Deviation(f"{EXTRA_PARTITION}:{ids[0]}", EXTRA_PARTITION, self.grid.storey, None, spaces + walls,
                         outline.wkt, centre.x, centre.y, sureness(group, c), element_evidence(group),
                         min(e["first_s"] for e in group), max(e["last_s"] for e in group), summary)

    def _doubles_a_wall(self, outline, u: tuple[float, float]) -> bool:
        """Whether a wall-like element lies along a BIM wall, parallel to it and mostly within
        :attr:`DeviationConfig.double_within_m` of it: that wall, seen where the pose estimate's drift
        put it, not a partition of its own."""
        return doubles_a_wall(outline, u, zip((w.footprint for w in self.walls), self.axis_rad),
                              self.config.double_within_m)

    def _room_label(self, at: Point) -> str:
        space = next((s for s in self.site.building.spaces_on(self.grid.storey) if s.footprint.contains(at)), None)
        return f" in {space.label}" if space is not None else ""
