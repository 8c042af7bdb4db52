"""A BCF topic's snapshot: the robot's map of the storey around one finding, seen from above, north up.

The picture covers the square that the topic's viewpoint camera sees (:func:`view_half_width_m`), so
that a BIM tool that opens the viewpoint and a person who looks at the snapshot see the same place.
"""

from __future__ import annotations

import io
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from bimnav.app.sanitize import plot_text  # noqa: E402
from bimnav.building import Building  # noqa: E402
from bimnav.geometry.polygons import polygon_parts  # noqa: E402
from bimnav.grid import OccupancyGrid  # noqa: E402

FIELD_OF_VIEW_DEG = 60.0  # the viewpoint camera's vertical (and, square, horizontal) field of view
SNAPSHOT_PX = 400


def camera_height_m(half_width_m: float) -> float:
    """How high above the floor a camera looking straight down with :data:`FIELD_OF_VIEW_DEG` must be
    to see ``half_width_m`` either side of the point below it.

    >>> round(camera_height_m(math.tan(math.radians(30.0))), 6)
    1.0
    """
    return half_width_m / math.tan(math.radians(FIELD_OF_VIEW_DEG / 2))


def snapshot_png(building: Building, grid: OccupancyGrid, centre_xy: tuple[float, float], half_width_m: float, *,
                 highlight: tuple[str, ...] = (), hazards=(), cross: bool = True) -> bytes:
    """A PNG (:data:`SNAPSHOT_PX` square) of ``grid`` within ``half_width_m`` of ``centre_xy``: walls,
    rooms (``highlight``'s outlined in orange, ``hazards``' filled red) and, with ``cross``, the finding's
    point as a red cross."""
    cx, cy = centre_xy
    fig, ax = plt.subplots(figsize=(SNAPSHOT_PX / 100, SNAPSHOT_PX / 100), dpi=100)
    window, extent = _window(grid, centre_xy, half_width_m)  # only the cells in view are drawn
    if window is not None:
        occupied = grid.occupied[window]
        image = np.ones(occupied.shape + (3,))
        image[grid.unknown[window]] = (0.85, 0.85, 0.85)
        image[grid.glass_zone[window] & ~occupied] = (0.86, 0.93, 1.0)
        image[occupied] = (0.1, 0.1, 0.1)
        ax.imshow(image, origin="lower", extent=extent, interpolation="nearest")
    hazard_ids, marked = set(hazards), set(highlight)
    for space in building.spaces_on(grid.storey):
        sx0, sy0, sx1, sy1 = space.footprint.bounds
        if sx1 < cx - half_width_m or sx0 > cx + half_width_m or sy1 < cy - half_width_m or sy0 > cy + half_width_m:
            continue  # out of view
        for polygon in polygon_parts(space.footprint):
            coords = np.asarray(polygon.exterior.coords)
            if space.id in hazard_ids:
                ax.add_patch(PolygonPatch(coords, closed=True, facecolor=(0.9, 0.2, 0.2, 0.35), edgecolor="none"))
            ax.add_patch(PolygonPatch(coords, closed=True, fill=False,
                                      edgecolor="darkorange" if space.id in marked else (0.3, 0.5, 0.9, 0.6),
                                      linewidth=2.5 if space.id in marked else 0.8))
        x, y = space.interior_point
        if abs(x - cx) < half_width_m and abs(y - cy) < half_width_m:
            ax.text(x, y, plot_text(space.label, max_chars=40), ha="center", va="center", fontsize=7, color="navy",
                    clip_on=True)
    if cross:
        ax.plot([cx], [cy], marker="x", markersize=12, markeredgewidth=3, color="red")
    ax.set_xlim(cx - half_width_m, cx + half_width_m)
    ax.set_ylim(cy - half_width_m, cy + half_width_m)
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)  # the picture is exactly the camera's square
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=100, pil_kwargs={"compress_level": 1})  # a little larger, much sooner
    plt.close(fig)
    return out.getvalue()


def _window(grid: OccupancyGrid, centre_xy: tuple[float, float], half_width_m: float):
    """The slice of ``grid``'s cells that the square of ``half_width_m`` about ``centre_xy`` touches, and its
    world extent ``(x0, x1, y0, y1)``; ``(None, None)`` when the square misses the grid."""
    frame = grid.frame
    (cx, cy), res = centre_xy, frame.resolution_m
    col0 = max(0, math.floor((cx - half_width_m - frame.origin_x_m) / res))
    col1 = min(frame.cols, math.ceil((cx + half_width_m - frame.origin_x_m) / res))
    row0 = max(0, math.floor((cy - half_width_m - frame.origin_y_m) / res))
    row1 = min(frame.rows, math.ceil((cy + half_width_m - frame.origin_y_m) / res))
    if col0 >= col1 or row0 >= row1:
        return None, None
    extent = (frame.origin_x_m + col0 * res, frame.origin_x_m + col1 * res,
              frame.origin_y_m + row0 * res, frame.origin_y_m + row1 * res)
    return (slice(row0, row1), slice(col0, col1)), extent
