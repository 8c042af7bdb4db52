"""rasterize (batched: shapely 2's vectorised geometry, one PIL fill per ring) against the one-footprint-at-a-time
rasterizer it replaced, kept here as the reference: cell for cell, on the real models' storeys, the demo
building, the scale benchmark's site, and random footprints (holes, multi-polygons, overlaps, slivers,
empties and other geometry kinds among them)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageDraw
from shapely.geometry import GeometryCollection, LineString, MultiPolygon, Point, Polygon, box

from bimnav.errors import GridError
from bimnav.geometry.polygons import polygon_parts
from bimnav.grid import build_occupancy_grid, occupancy
from bimnav.grid.frame import GridFrame
from bimnav.grid.occupancy import rasterize

MODELS = ["Office_A_20110811.ifc", "AC11-Institute-Var-2-IFC.ifc", "duplex.ifc", "FamilyHouse_AC13.ifc",
          "AC90R1-niedriha-V2-2x3.ifc", "AC20-FZK-Haus.ifc", "ExampleHOM.ifc",
          "3rooms_Heater_AirTerminal_Table_with_SB.ifc", "04.ifc", "02.ifc", "tested_sample_project.ifc"]


def reference_rasterize(frame, footprints, *, touching=False):
    """grid.occupancy.rasterize as it was (bimnav at f8c3ece)."""
    image = Image.new("1", (frame.cols, frame.rows), 0)
    draw = ImageDraw.Draw(image)
    scale = 1.0 / frame.resolution_m

    def pixels(ring):
        coords = np.asarray(ring.coords)
        return list(zip((coords[:, 0] - frame.origin_x_m) * scale - 0.5, (coords[:, 1] - frame.origin_y_m) * scale - 0.5))

    for footprint in footprints:
        if footprint is None or footprint.is_empty:
            continue
        if touching:
            footprint = footprint.buffer(frame.resolution_m / 2, join_style="mitre")
        for polygon in polygon_parts(footprint):
            draw.polygon(pixels(polygon.exterior), fill=1, outline=1)
            for hole in polygon.interiors:
                draw.polygon(pixels(hole), fill=0, outline=0)
    return np.array(image, dtype=bool)


class Recorder:
    """Wraps rasterize to keep every call's arguments, so a whole grid's calls can be replayed on the reference."""

    def __init__(self):
        self.calls = []

    def __call__(self, frame, footprints, *, touching=False):
        footprints = list(footprints)
        result = rasterize(frame, footprints, touching=touching)
        self.calls.append((frame, footprints, touching, result.copy()))
        return result


def _replay(calls) -> int:
    cells = 0
    for frame, footprints, touching, result in calls:
        expected = reference_rasterize(frame, footprints, touching=touching)
        assert result.dtype == bool and result.shape == expected.shape and result.flags.writeable
        assert np.array_equal(result, expected), (len(footprints), touching, int((result != expected).sum()))
        cells += int(expected.sum())
    return cells


def _grids(monkeypatch, building) -> list:
    recorder = Recorder()
    monkeypatch.setattr(occupancy, "rasterize", recorder)
    for storey in building.storeys or (None,):
        try:
            grid = build_occupancy_grid(building, None if storey is None else storey.id,
                                        hazards=[s.id for s in building.spaces[:2]])
        except GridError:  # a storey with nothing on it
            continue
        grid.set_keepout([s.footprint for s in building.spaces[2:5]])
    return recorder.calls


@pytest.mark.parametrize("name", MODELS)
def test_real_models_rasterize_as_before(monkeypatch, load_real, name):
    calls = _grids(monkeypatch, load_real(name))
    assert calls
    assert _replay(calls) > 0


def test_the_demo_building_rasterizes_as_before(monkeypatch, demo_building):
    calls = _grids(monkeypatch, demo_building)
    assert _replay(calls) > 0


def test_the_scale_site_rasterizes_as_before():
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from bench_scale import site_footprints

    walls = site_footprints(600)
    res = 0.05
    frame = GridFrame(-res, -res, res, rows=602, cols=602)
    for touching in (True, False):
        assert np.array_equal(rasterize(frame, walls, touching=touching),
                              reference_rasterize(frame, walls, touching=touching))


def _random_footprint(rng: np.random.Generator):
    kind = rng.integers(9)
    x, y = rng.uniform(-2.0, 12.0, 2)
    w, h = rng.uniform(0.005, 3.0, 2)
    if kind == 0:  # a rotated sliver, thinner than a cell
        a = rng.uniform(0, np.pi)
        d = np.array([np.cos(a), np.sin(a)])
        n = np.array([-d[1], d[0]]) * rng.uniform(0.002, 0.04)
        p = np.array([x, y])
        return Polygon([p, p + d * w, p + d * w + n, p + n])
    if kind == 1:  # a room with a hole or two
        outer = box(x, y, x + w + 1, y + h + 1)
        holes = [box(x + 0.2, y + 0.2, x + 0.2 + w / 3, y + 0.2 + h / 3).exterior.coords]
        if rng.random() < 0.5:
            holes.append(box(x + w / 2 + 0.4, y + h / 2 + 0.4, x + w + 0.8, y + h + 0.8).exterior.coords)
        return Polygon(outer.exterior.coords, holes)
    if kind == 2:
        return MultiPolygon([box(x, y, x + w, y + h), box(x + w + 0.3, y, x + 2 * w + 0.3, y + h / 2)])
    if kind == 3:  # a random star-ish polygon (may be invalid: self-touching)
        k = int(rng.integers(3, 12))
        angles = np.sort(rng.uniform(0, 2 * np.pi, k))
        radii = rng.uniform(0.05, 2.0, k)
        return Polygon(np.column_stack((x + radii * np.cos(angles), y + radii * np.sin(angles))))
    if kind == 4:
        return [None, Polygon(), GeometryCollection(), LineString([(x, y), (x + w, y + h)]), Point(x, y)][
            int(rng.integers(5))]
    if kind == 5:  # a disc (many vertices)
        return Point(x, y).buffer(w / 2)
    if kind == 6:  # off the grid, partly or wholly
        return box(x - 15, y - 15, x - 15 + w * 3, y - 15 + h * 3)
    return box(x, y, x + w, y + h)


@pytest.mark.parametrize("seed", range(12))
def test_random_footprints_rasterize_as_before(seed):
    rng = np.random.default_rng(seed)
    res = float(rng.choice([0.05, 0.1, 0.025]))
    frame = GridFrame(float(rng.uniform(-1.0, 0.5)), float(rng.uniform(-1.0, 0.5)), res,
                      rows=int(rng.integers(40, 300)), cols=int(rng.integers(40, 300)))
    footprints = [_random_footprint(rng) for _ in range(int(rng.integers(0, 80)))]
    for touching in (True, False):
        assert np.array_equal(rasterize(frame, footprints, touching=touching),
                              reference_rasterize(frame, footprints, touching=touching)), touching
    assert not rasterize(frame, [], touching=True).any()
    assert rasterize(frame, iter(footprints)).shape == (frame.rows, frame.cols)
