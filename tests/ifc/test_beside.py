"""What is made from a building opened from the building cache is kept beside it (bimnav.ifc.beside): the next
process that opens the model starts with the same semantic map, rasters, twin's world and route as one that
makes them; another file, other reading options or a building made in memory make them afresh."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.services.twin import digital_twin, start_place
from bimnav.building import kept as kept_module
from bimnav.grid import cache as grid_cache
from bimnav.grid import occupancy
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.localization.particle_filter import AmclConfig, ParticleFilter, _likelihood_field
from bimnav.navigation import Site
from bimnav.sim import world


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("BIMNAV_CACHE_DIR", str(folder))
    monkeypatch.setattr(grid_cache, "KEPT_BYTES", 0)  # the demo's arrays are small: keep them too
    return folder


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    return write_demo_building(tmp_path_factory.mktemp("beside") / "demo.ifc")


def _new_process() -> None:
    """What a new process would not have: the values made in this one."""
    grid_cache.CACHE.clear()
    occupancy._RASTERS.clear()
    world._WORLDS.clear()


def _kept(folder) -> dict[str, int]:
    names: dict[str, int] = {}
    for path in (folder / "beside").glob("*.pickle"):
        name = path.name.rsplit("-", 1)[0].replace("-", " ")
        names[name] = names.get(name, 0) + 1
    return names


def _start(building):
    """What the operator server makes at its start: the site (its semantic map) and the twin in the first room."""
    site = Site(building)
    twin = digital_twin(site, start_place(building, None), localization="bridge")
    return site, twin


def _made(monkeypatch) -> list[str]:
    """The names of the values made (not read from beside the building) from here on."""
    made: list[str] = []
    real = kept_module.kept

    def counting(name, building, options, make, **kw):
        return real(name, building, options, lambda: (made.append(name), make())[1], **kw)
    for module in (kept_module, grid_cache, occupancy, world):
        monkeypatch.setattr(module, "kept", counting, raising=False)
    import bimnav.navigation.site as site_module
    monkeypatch.setattr(site_module, "kept", counting)
    return made


def test_the_next_start_reads_what_the_first_made_and_gets_the_same_maps_and_route(cache_dir, demo_file, monkeypatch):
    uncached = load_building(demo_file, cache=False)  # a building of no cache: everything made, nothing kept
    _new_process()
    site0, twin0 = _start(uncached)
    assert set(_kept(cache_dir)) <= {"arrays"}  # only the arrays, kept by their cells alone
    load_building(demo_file)  # read, and stored
    _new_process()
    first = load_building(demo_file)  # opened from the cache
    _start(first)
    assert {"semantic map", "storey raster", "sim world", "arrays"} <= set(_kept(cache_dir))
    _new_process()
    made = _made(monkeypatch)
    second = load_building(demo_file)
    site2, twin2 = _start(second)
    assert made == []  # all of it read from beside the building
    assert site2.planner.map.building is second  # the live building, not a copy of it
    assert site2.planner.map.space(second.spaces[0].id) is second.spaces[0]
    for name in ("occupied", "unknown", "keepout", "glass_zone", "speed"):
        assert np.array_equal(getattr(twin2.grid, name), getattr(twin0.grid, name)), name
    assert twin2.grid.door_cells.keys() == twin0.grid.door_cells.keys()
    assert np.array_equal(twin2.simulator.world.static, twin0.simulator.world.static)
    assert twin2.simulator.true_pose() == twin0.simulator.true_pose()
    clip = AmclConfig().field_clip_m  # the likelihood field kept, against one made here
    field = ParticleFilter(twin2.grid).field
    assert np.array_equal(field, _likelihood_field(twin0.grid.occupied, twin0.grid.frame.resolution_m, clip)[1])
    rooms = [s.id for s in second.spaces if s.storey == twin2.grid.storey]
    route0, route2 = site0.planner.route(rooms[0], rooms[-1]), site2.planner.route(rooms[0], rooms[-1])
    assert route2.rooms == route0.rooms and route2.doors == route0.doors
    assert route2.total_weight == pytest.approx(route0.total_weight, abs=0)


def test_other_reading_options_or_another_file_make_them_afresh(cache_dir, demo_file, tmp_path, monkeypatch):
    load_building(demo_file)
    _new_process()
    Site(load_building(demo_file))
    assert _kept(cache_dir)["semantic map"] == 1
    made = _made(monkeypatch)
    Site(load_building(demo_file, use_space_boundaries=False))  # other settings: another building entry
    assert made == ["semantic map"] and _kept(cache_dir)["semantic map"] == 2
    edited = tmp_path / "edited.ifc"
    edited.write_text(demo_file.read_text(encoding="utf-8").replace("'B-100'", "'B-100A'"),
                      encoding="utf-8")
    Site(load_building(edited))
    assert made == ["semantic map", "semantic map"] and _kept(cache_dir)["semantic map"] == 3


def test_with_the_cache_off_nothing_is_kept(cache_dir, demo_file, monkeypatch):
    monkeypatch.setenv("BIMNAV_CACHE_DIR", "off")  # (a building made in memory: the first test)
    Site(load_building(demo_file))
    assert not (cache_dir / "beside").exists()


def test_a_value_kept_that_cannot_be_read_is_made_afresh(cache_dir, demo_file, monkeypatch):
    load_building(demo_file)
    Site(load_building(demo_file))
    (path,) = (cache_dir / "beside").glob("semantic-map-*.pickle")
    path.write_bytes(path.read_bytes()[:100])  # cut short
    made = _made(monkeypatch)
    site = Site(load_building(demo_file))
    assert made == ["semantic map"] and len(site.planner.map.graph.nodes) > 0


def test_another_process_is_handed_the_way_to_open_the_building_not_the_building(cache_dir, demo_file):
    import pickle

    from bimnav.ifc.cache import reopen

    assert reopen(load_building(demo_file, cache=False)) is None  # made here: it is sent whole
    building = load_building(demo_file)
    handed = reopen(building)
    assert handed is not None and len(pickle.dumps(handed)) < 1000 < len(pickle.dumps(building)) // 10
    opened = pickle.loads(pickle.dumps(handed)).open()
    assert opened == building and opened.source == building.source and opened is not building


def test_the_least_recently_used_go_past_the_count_or_the_bytes_but_never_the_newest(tmp_path):
    import os

    from bimnav.ifc.beside import prune

    files = []
    for age, size in enumerate([50, 40, 30, 20, 10]):  # the first the newest
        path = tmp_path / f"v{age}.pickle"
        path.write_bytes(bytes(size))
        os.utime(path, (1e9 - age, 1e9 - age))
        files.append(path)
    prune(tmp_path.glob("*.pickle"), keep=4, keep_bytes=10_000)
    assert [p.exists() for p in files] == [True, True, True, True, False]
    prune(tmp_path.glob("*.pickle"), keep=4, keep_bytes=100)  # 50 + 40 fit, 30 more does not
    assert [p.exists() for p in files] == [True, True, False, False, False]
    prune(tmp_path.glob("*.pickle"), keep=4, keep_bytes=1)
    assert [p.exists() for p in files] == [True, False, False, False, False]
