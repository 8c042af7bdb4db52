"""Missions between random rooms of real floors: the pairs are drawn where the grid joins them, and
the missions succeed."""

from __future__ import annotations

import pytest


@pytest.mark.slow
def test_missions_between_random_rooms_of_real_floors_succeed_where_the_grid_joins_them(tmp_path):
    """The missions experiment, small: a random pair per building (the demo, Office_A, AC11, duplex, and
    04.ifc, whose rooms are derived from its walls and doors), seeds 0-1. The pairs are ones the grid
    joins and lie on one storey; every mission succeeds."""
    from bimnav.experiments.missions import run_missions_experiment

    summary = run_missions_experiment(tmp_path, pairs=1)
    assert set(summary["buildings"]) == {"demo", "Office_A_20110811", "AC11-Institute-Var-2-IFC", "duplex", "04"}
    for entry in summary["buildings"].values():
        assert entry["runs"] == 2 and entry["succeeded"] == 2, entry["failures"]
        assert entry["collisions"] == 0
    assert all(r["start"].startswith("R-") and r["goal"].startswith("R-")  # 04.ifc's derived rooms' names
               for r in summary["buildings"]["04"]["runs_detail"])
    assert "Office\\_A\\_20110811.ifc" in (tmp_path / "missions.md").read_text()  # as Markdown shows a name


def test_random_pairs_lie_on_one_storey_and_are_joined_on_the_grid(load_real):
    from bimnav.experiments.missions import random_pairs

    building = load_real("duplex.ifc")
    pairs = random_pairs(building, 30)
    assert len(pairs) == len(set(pairs)) == 30
    assert all(building.space(a).storey == building.space(b).storey for a, b in pairs)
    assert all(min(building.space(a).area_m2, building.space(b).area_m2) >= 4.0 for a, b in pairs)
    assert pairs == random_pairs(building, 30)  # the same draw each time
    from bimnav.navigation import Site

    planner = Site(building).planner  # the room graph agrees: a route exists for each
    assert all(planner.route(a, b).rooms[-1] == b for a, b in pairs)
