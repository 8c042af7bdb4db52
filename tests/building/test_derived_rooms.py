"""Rooms from walls and doors: on models that have IfcSpace, derive rooms as if they had none
and compare with the spaces the model draws; on models with none, the rooms make routes possible."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from shapely import STRtree
from shapely.geometry import box

from bimnav.building.derived_rooms import derive_rooms
from bimnav.grid import build_occupancy_grid, rasterize
from conftest import bimnav_cli, shared_ifc

# the spaces of 4 m² or more one derived room matches with IoU >= 0.7, measured on this machine; the
# rest are open-plan spaces the model parts with room separation lines only (no wall, no narrowing)
MODELS = {"demo": 1.0, "AC11-Institute-Var-2-IFC.ifc": 1.0, "Office_A_20110811.ifc": 0.88,
          "FamilyHouse_AC13.ifc": 0.84, "duplex.ifc": 0.33}


def _model(name, tmp_path_factory):
    if name == "demo":
        from bimnav.ifc.demo import write_demo_building

        return write_demo_building(tmp_path_factory.mktemp("demo") / "demo.ifc")
    return shared_ifc(name)


def _matched(spaces, derived) -> tuple[int, int]:
    tree = STRtree([d.footprint for d in derived])
    big = [s for s in spaces if s.area_m2 >= 4.0]
    hits = 0
    for space in big:
        ious = [space.footprint.intersection(derived[int(i)].footprint).area
                / space.footprint.union(derived[int(i)].footprint).area for i in tree.query(space.footprint)]
        hits += max(ious, default=0.0) >= 0.7
    return hits, len(big)


def _walled_apart(building, storey) -> dict[str, int]:
    """Each space's floor component on the occupancy grid with every door closed: spaces in different
    components are separated by walls (or closed doors)."""
    grid = build_occupancy_grid(building, storey, closed_doors=[d.id for d in building.doors])
    free = ~grid.occupied
    labels, _ = ndimage.label(free)
    out = {}
    for space in building.spaces_on(storey):
        inside = labels[rasterize(grid.frame, [space.footprint]) & free]
        if inside.size:
            out[space.id] = int(np.bincount(inside).argmax())
    return out


@pytest.mark.slow
def test_derived_rooms_match_the_model_s_spaces_and_never_straddle_a_wall(tmp_path_factory):
    """Over the five models, 85 % of the spaces of 4 m² or more have a derived room with IoU >= 0.7
    (each model no worse than measured here), and no derived room spreads over two spaces that
    walls or closed doors keep apart."""
    from bimnav.ifc import load_building

    matched = total = 0
    straddling = []
    for name, floor in MODELS.items():
        path = _model(name, tmp_path_factory)
        real, derived_building = load_building(path), load_building(path, derive_rooms=True)
        derived = [s for s in derived_building.spaces if s.derived]
        assert derived and len(derived) == len(derived_building.spaces)
        hits, big = _matched(real.spaces, derived)
        print(f"{name}: {hits}/{big} of the spaces of 4 m² or more matched (IoU >= 0.7)")
        assert hits / big >= floor - 0.005, name
        matched, total = matched + hits, total + big
        for storey in {s.storey for s in real.spaces}:
            apart = _walled_apart(real, storey)
            for room in (d for d in derived if d.storey == storey):
                over = {apart[s.id] for s in real.spaces_on(storey) if s.id in apart
                        and s.footprint.intersection(room.footprint).area > max(1.0, 0.25 * s.area_m2)}
                if len(over) > 1:
                    straddling.append((name, room.name))
    assert matched / total >= 0.85
    assert not straddling, f"derived rooms straddling spaces that walls keep apart: {straddling}"


ROOMS = [box(0, 0, 8, 0.2), box(0, 3.8, 8, 4), box(0, 0, 0.2, 4), box(7.8, 0, 8, 4)]  # a 8 m × 4 m shell


def test_a_wall_parts_the_shell_in_two_rooms_and_a_drafting_gap_does_not_join_them():
    middle = [box(3.9, 0.2, 4.1, 1.9), box(3.9, 2.0, 4.1, 3.8)]  # 10 cm apart: drawn carelessly, still a wall
    rooms = derive_rooms(ROOMS + middle)
    assert [round(r.area, 1) for r in rooms] == [13.3, 13.3]
    assert all(r.within(box(0.2, 0.2, 7.8, 3.8).buffer(1e-6)) for r in rooms)  # inside the shell, to the faces


def test_a_doorway_a_metre_wide_joins_and_a_door_s_plan_parts_again():
    doorway = [box(3.9, 0.2, 4.1, 1.5), box(3.9, 2.5, 4.1, 3.8)]
    assert len(derive_rooms(ROOMS + doorway)) == 1
    door = box(3.95, 1.5, 4.05, 2.5)  # the door standing in it (a wall cut for it, as some exporters do)
    assert len(derive_rooms(ROOMS + doorway + [door])) == 2


def test_the_outside_a_shaft_and_nothing_are_no_rooms():
    shaft = [box(2, 2, 2.6, 2.1), box(2, 2.6, 2.6, 2.7), box(2, 2, 2.1, 2.7), box(2.5, 2, 2.6, 2.7)]  # 0.3 m²
    rooms = derive_rooms(ROOMS + shaft)
    assert len(rooms) == 1 and rooms[0].area == pytest.approx(7.6 * 3.6 - 0.7 * 0.7, abs=0.15)
    assert derive_rooms([box(0, 0, 5, 0.2)]) == [] and derive_rooms([]) == []


def test_the_cli_derives_rooms_on_request_and_writes_them_into_a_copy(tmp_path):
    """plan on the demo with --derive-rooms sees R-… rooms only; inspect --write-rooms writes a copy."""
    import json

    from bimnav.ifc.demo import write_demo_building

    demo = write_demo_building(tmp_path / "demo.ifc")
    out = bimnav_cli("inspect", demo, "--derive-rooms", "--json", "--write-rooms", tmp_path / "rooms.ifc")
    assert out.returncode == 0, out.stderr
    spaces = json.loads(out.stdout)["spaces"]
    assert spaces and all(s["derived"] and s["name"].startswith("R-") for s in spaces)
    assert (tmp_path / "rooms.ifc").exists() and "derived rooms into" in out.stderr
    out = bimnav_cli("plan", demo, "--derive-rooms", "--from", "CORRIDOR OUEST", "--to", "R-01")
    assert out.returncode == 2 and "no room called 'CORRIDOR OUEST'" in out.stderr  # the model's rooms set aside
