"""The demo floor's series of site states (bimnav.ifc.demo_series): every run's file is IFC that bimnav reads,
its elements keep their GlobalIds from file to file, and truth.json lists exactly the differences between
consecutive files, as an oracle reads them from the files themselves with IfcOpenShell (the walls by
GlobalId, the pallets from the scenario property set) and bimnav's reader (where walls and doors stand).
The unchanged series' files do not differ and its truth is empty; a seed writes the same series each time."""

from __future__ import annotations

import json
from collections import Counter

import ifcopenshell
import ifcopenshell.util.element
import pytest
from shapely import wkt
from shapely.geometry import Point, box

from bimnav.errors import BimnavError
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.ifc.demo_series import site_states, write_demo_series

DOOR_REACH_M = 1.5  # pallets this near a door's middle stand against it


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    return write_demo_building(tmp_path_factory.mktemp("design") / "design.ifc")


def _walls(model) -> dict[str, str]:
    return {w.GlobalId: w.Name for w in model.by_type("IfcWall")}


def _pallets(model) -> dict[str, object]:
    """The boxes of the file's scenario, by name: their footprints."""
    (building,) = model.by_type("IfcBuilding")
    scenario = json.loads(ifcopenshell.util.element.get_psets(building)["BIMNAV_Scenario"]["Scenario"])
    return {b["name"]: box(b["centre"][0] - b["size_m"][0] / 2, b["centre"][1] - b["size_m"][1] / 2,
                           b["centre"][0] + b["size_m"][0] / 2, b["centre"][1] + b["size_m"][1] / 2)
            for b in scenario["boxes"]}


def _oracle(design_model, before, after, doors) -> Counter:
    """The changes from file ``before`` to ``after``, read from the files: (kind, status, element, place)."""
    planned = _walls(design_model)
    was, now = _walls(before), _walls(after)
    found: Counter = Counter()
    for gid in planned:
        if gid in was and gid not in now:
            found["wall_not_built", "new", gid, None] += 1
        if gid not in was and gid in now:
            found["wall_not_built", "resolved", gid, None] += 1
    building_after = load_building(after.path)
    building_before = load_building(before.path)
    for gids, status, building in ((set(now) - set(was), "new", building_after),
                                   (set(was) - set(now), "resolved", building_before)):
        for gid in gids - set(planned):
            place = _place(next(w for w in building.walls if w.id == gid).footprint)
            found["extra_partition", status, None, place] += 1
            found["new_element", status, None, place] += 1
    old, new = _pallets(before), _pallets(after)
    for name in set(old) | set(new):
        if name in old and name in new and old[name].equals(new[name]):
            continue
        for pallets, status in ((old.get(name), "resolved"), (new.get(name), "new")):
            if pallets is None:
                continue
            found["new_element", status, None, _place(pallets)] += 1
            for door in doors:
                if pallets.centroid.distance(Point(door.centre)) < DOOR_REACH_M:
                    found["door_blocked", status, door.id, None] += 1
    return found


def _place(shape) -> tuple[float, float]:
    return round(shape.centroid.x, 1), round(shape.centroid.y, 1)


@pytest.mark.parametrize("seed", [0, 3])
def test_the_truth_is_what_differs_between_consecutive_files(design, tmp_path, seed):
    truth = json.loads(write_demo_series(tmp_path, seed=seed).read_text())
    assert truth["files"] == [f"run-{k:02d}.ifc" for k in range(1, 6)]
    design_model = ifcopenshell.open(str(design))
    doors = load_building(design).doors
    models = [ifcopenshell.open(str(tmp_path / name)) for name in truth["files"]]
    for model in models:
        model.path = tmp_path / truth["files"][models.index(model)]
    total = 0
    for pair, before, after in zip(truth["changes"], models, models[1:]):
        listed = Counter((c["kind"], c["status"], c["element"],
                          None if c["element"] else _place(wkt.loads(c["footprint_wkt"]))) for c in pair["changes"])
        assert listed == _oracle(design_model, before, after, doors), (pair["since"], pair["until"])
        total += len(pair["changes"])
    assert total >= 8  # the series changes: a wall put up, a partition, a door blocked, pallets moved


def test_every_run_reads_and_keeps_its_elements_global_ids(design, tmp_path):
    truth = json.loads(write_demo_series(tmp_path, seed=2).read_text())
    planned = load_building(design)
    ids = {(type(e).__name__, e.name): e.id for e in (*planned.spaces, *planned.doors, *planned.walls, *planned.storeys)}
    seen_walls: dict[str, str] = {}
    for name in truth["files"]:
        building = load_building(tmp_path / name)
        assert len(building.spaces) == len(planned.spaces) and len(building.doors) == len(planned.doors)
        for element in (*building.spaces, *building.doors, *building.walls, *building.storeys):
            key = (type(element).__name__, element.name)
            if key in ids:
                assert element.id == ids[key], key
            if key[0] == "Wall":
                assert seen_walls.setdefault(element.name, element.id) == element.id  # a new wall's too


def test_the_unchanged_series_has_no_change_and_a_seed_writes_the_same_series(tmp_path):
    truth = json.loads(write_demo_series(tmp_path / "same", seed=1, unchanged=True).read_text())
    assert all(pair["changes"] == [] for pair in truth["changes"]) and len(truth["changes"]) == 4
    models = [ifcopenshell.open(str(tmp_path / "same" / name)) for name in truth["files"]]
    assert all(_walls(m) == _walls(models[0]) and _pallets(m).keys() == _pallets(models[0]).keys()
               and all(_pallets(m)[k].equals(v) for k, v in _pallets(models[0]).items()) for m in models)
    again = write_demo_series(tmp_path / "again", seed=1).read_text()
    assert again == write_demo_series(tmp_path / "twice", seed=1).read_text()
    assert len({str(site_states(5, seed=s)) for s in range(5)}) == 5  # the seeds draw other series


def test_a_series_of_fewer_than_two_runs_is_refused(tmp_path):
    with pytest.raises(BimnavError, match="at least 2 runs"):
        write_demo_series(tmp_path, runs=1)


@pytest.mark.parametrize("runs", [3, 5, 8])
def test_a_spot_a_stack_left_stays_empty_that_run(runs):
    """Where one stack left a spot and another stood in it by the evening, the floor looks the same to every
    sensor though the truth would list two changes: the series never does that (3-run seed 0 delivers its
    second stack on the day the first moves)."""
    for seed in range(200):
        states = site_states(runs, seed=seed)
        for before, after in zip(states, states[1:]):
            left = {spot for spot, now in zip(before.stacks, after.stacks) if spot is not None and spot != now}
            assert not left & set(after.stacks), (seed, before.stacks, after.stacks)
