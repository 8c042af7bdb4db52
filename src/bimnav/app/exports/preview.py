"""``preview.png``: the floor as a person would look at it — rooms labelled, doors, glass, hazards."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from bimnav.app.sanitize import plot_text  # noqa: E402
from bimnav.building import Building  # noqa: E402
from bimnav.geometry.polygons import polygon_parts  # noqa: E402
from bimnav.grid import OccupancyGrid  # noqa: E402


def write_preview(path: Path, building: Building, grid: OccupancyGrid, *, hazards=(), title: str | None = None,
                  route_xy: np.ndarray | None = None, routes=()) -> Path:
    """``routes``: more paths to draw, each ``(xy, colour, label)``, with a legend."""
    frame = grid.frame
    x0, y0, x1, y1 = frame.bounds
    extent = (x0, x1, y0, y1)
    width = extent[1] - extent[0]
    height = extent[3] - extent[2]
    fig, ax = plt.subplots(figsize=(min(16, max(6, width / 3)), min(12, max(4, height / 3)) + 0.6))
    image = np.ones(frame.shape + (3,))
    image[grid.unknown] = (0.85, 0.85, 0.85)
    image[grid.glass_zone & ~grid.occupied] = (0.86, 0.93, 1.0)
    image[grid.occupied] = (0.1, 0.1, 0.1)
    ax.imshow(image, origin="lower", extent=extent, interpolation="nearest")
    hazard_ids = set(hazards)
    for space in building.spaces_on(grid.storey):
        for polygon in polygon_parts(space.footprint):
            flagged = space.id in hazard_ids
            ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True,
                                      facecolor=(0.9, 0.2, 0.2, 0.35) if flagged else (0.3, 0.5, 0.9, 0.08),
                                      edgecolor=(0.8, 0.1, 0.1) if flagged else (0.3, 0.5, 0.9, 0.5),
                                      linestyle="--" if flagged else "-", linewidth=1.2 if flagged else 0.6))
        x, y = space.interior_point
        ax.text(x, y, plot_text(space.label, max_chars=40), ha="center", va="center", fontsize=7,
                color="darkred" if space.id in hazard_ids else "navy")
    for wall in building.walls:
        if wall.is_glass and wall.storey == grid.storey:
            for polygon in polygon_parts(wall.footprint):
                ax.fill(*polygon.exterior.xy, color=(0.2, 0.6, 1.0))
    for door in building.doors:
        if door.storey != grid.storey:
            continue
        closed = door.id in grid.closed_doors
        ax.plot(*door.centre, marker="s", markersize=4, color="red" if closed else "darkorange")
    if route_xy is not None and len(route_xy):
        ax.plot(route_xy[:, 0], route_xy[:, 1], color="gold", linewidth=2)
    for xy, colour, label in routes:
        ax.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=2, label=label)
    if routes:
        ax.legend(loc="best", fontsize=8)
    storey = next((s.name for s in building.storeys if s.id == grid.storey), "")
    ax.set_title(title or f"{plot_text(building.name)} — {plot_text(storey)}", fontsize=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
