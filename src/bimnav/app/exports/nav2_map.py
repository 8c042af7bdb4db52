"""Nav2 map_server files: ``map.yaml`` + ``map.pgm``, and costmap-filter masks in the same format.

Trinary maps: occupied cells are black (0), free white (254), unknown 205. With negate 0 a pixel
value x reads as occupancy p = (255 − x) / 255, so 0 → 1.0 (> occupied_thresh 0.65: occupied),
254 → 0.004 (< free_thresh 0.196: free) and 205 → 0.196 (neither: unknown). The thresholds are
the usual ones of ROS maps; with Nav2's map_saver default free_thresh of 0.25, 205 would read
as free, which is why it is not used here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bimnav.grid import GridFrame

OCCUPIED, FREE, UNKNOWN = 0, 254, 205
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.196


def write_map(directory: Path, name: str, frame: GridFrame, occupied: np.ndarray,
              unknown: np.ndarray | None = None) -> Path:
    """Write ``name.pgm`` and ``name.yaml`` in ``directory``; return the YAML path."""
    pixels = np.full(frame.shape, FREE, np.uint8)
    if unknown is not None:
        pixels[unknown] = UNKNOWN
    pixels[occupied] = OCCUPIED
    image = directory / f"{name}.pgm"
    write_pgm(image, np.flipud(pixels))  # image rows run top (max y) to bottom; grid rows the other way
    yaml_path = directory / f"{name}.yaml"
    yaml_path.write_text(
        f"image: {image.name}\n"
        "mode: trinary\n"
        f"resolution: {frame.resolution_m:g}\n"
        f"origin: [{frame.origin_x_m:.6f}, {frame.origin_y_m:.6f}, 0.0]\n"
        "negate: 0\n"
        f"occupied_thresh: {OCCUPIED_THRESH}\n"
        f"free_thresh: {FREE_THRESH}\n",
        encoding="ascii",
    )
    return yaml_path


def write_pgm(path: Path, pixels: np.ndarray) -> None:
    """A binary (P5) 8-bit greyscale PGM."""
    rows, cols = pixels.shape
    with path.open("wb") as stream:
        stream.write(f"P5\n# bimnav\n{cols} {rows}\n255\n".encode("ascii"))
        stream.write(np.ascontiguousarray(pixels, dtype=np.uint8).tobytes())
