"""Nav2 map_server files: the PGM's pixels and the YAML's fields, read back with a reader written here
from the map_server's documented rules, agree with the grid they were written from."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.exports.nav2_map import write_map, write_pgm
from bimnav.grid import GridFrame


def _read_pgm(path) -> np.ndarray:
    """A binary P5 PGM: magic, comments, width height, maxval, then the rows top to bottom."""
    data = path.read_bytes()
    fields, at = [], 0
    while len(fields) < 4:
        while data[at:at + 1].isspace():
            at += 1
        if data[at:at + 1] == b"#":
            at = data.index(b"\n", at) + 1
            continue
        end = at
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[at:end].decode())
        at = end
    magic, width, height, maxval = fields[0], int(fields[1]), int(fields[2]), int(fields[3])
    assert magic == "P5" and maxval == 255
    pixels = np.frombuffer(data[at + 1:], np.uint8)
    assert pixels.size == width * height
    return pixels.reshape(height, width)


def _read_yaml(path) -> dict:
    out = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(": ")
        out[key] = [float(v) for v in value.strip("[]").split(",")] if value.startswith("[") else value
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_cell_reads_back_as_occupied_free_or_unknown_as_written(tmp_path, seed):
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(5, 40, size=2)
    frame = GridFrame(float(rng.uniform(-10, 10)), float(rng.uniform(-10, 10)), float(rng.choice([0.05, 0.1, 0.25])),
                      int(rows), int(cols))
    occupied = rng.random((rows, cols)) < 0.3
    unknown = rng.random((rows, cols)) < 0.3
    yaml_path = write_map(tmp_path, "map", frame, occupied, unknown)
    meta = _read_yaml(yaml_path)
    assert meta["image"] == "map.pgm" and meta["mode"] == "trinary" and meta["negate"] == "0"
    assert float(meta["resolution"]) == pytest.approx(frame.resolution_m)
    assert meta["origin"] == pytest.approx([frame.origin_x_m, frame.origin_y_m, 0.0], abs=1e-6)
    image = _read_pgm(tmp_path / meta["image"])
    assert image.shape == (rows, cols)
    # map_server: p = (255 - x) / 255 with negate 0; occupied above occupied_thresh, free below free_thresh
    p = (255.0 - image.astype(float)) / 255.0
    read_occupied = np.flipud(p > float(meta["occupied_thresh"]))  # the image's first row is the top (max y)
    read_free = np.flipud(p < float(meta["free_thresh"]))
    assert np.array_equal(read_occupied, occupied)
    assert np.array_equal(read_free, ~occupied & ~unknown)
    assert np.array_equal(~read_occupied & ~read_free, unknown & ~occupied)


def test_without_an_unknown_layer_every_cell_is_occupied_or_free(tmp_path):
    frame = GridFrame(0.0, 0.0, 0.5, 2, 3)
    occupied = np.array([[True, False, False], [False, False, True]])
    write_map(tmp_path, "mask", frame, occupied)
    image = _read_pgm(tmp_path / "mask.pgm")
    assert image.tolist() == [[254, 254, 0], [0, 254, 254]]  # grid row 0 (y = 0) is the image's last row


def test_the_pgm_header_gives_width_then_height(tmp_path):
    write_pgm(tmp_path / "x.pgm", np.arange(6, dtype=np.uint8).reshape(2, 3))
    assert (tmp_path / "x.pgm").read_bytes() == b"P5\n# bimnav\n3 2\n255\n" + bytes(range(6))
