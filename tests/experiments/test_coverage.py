"""Paper Fig. 12: the semantic return trip sees more of the site than A*'s, driven, replayed, and over
every room of a storey."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.experiments.coverage import run_coverage_experiment


@pytest.fixture
def office_a():
    from conftest import shared_ifc

    return shared_ifc("Office_A_20110811.ifc")


@pytest.mark.slow
def test_the_semantic_return_trip_sees_more_of_the_site_than_a_star(tmp_path, office_a):
    summary = run_coverage_experiment(tmp_path, office_a=office_a, goals=0)  # the driven figure only
    for key, b in summary["buildings"].items():
        assert b["basic"]["outcomes"] == b["semantic"]["outcomes"] == ["SUCCEEDED", "SUCCEEDED"], key
        assert b["semantic"]["explored_area_m2"] > b["basic"]["explored_area_m2"] + 50, key
        # A* comes back the way it went: the rooms on the way back mirror the way out
        rooms = b["basic"]["rooms_visited"]
        assert rooms == rooms[::-1], key
        assert (tmp_path / f"coverage_{key}.png").exists()


def test_a_replayed_round_trip_sees_what_its_path_passes_and_the_semantic_return_takes_another_way(tmp_path):
    from bimnav.app.services.twin import digital_twin
    from bimnav.experiments.coverage import replayed_round_trip
    from bimnav.experiments.report import demo_model
    from bimnav.navigation import Site
    from bimnav.navigation.cascade import plan_basic

    building = demo_model(tmp_path)
    basic = replayed_round_trip(building, "CORRIDOR OUEST", "CORRIDOR EST", "basic")
    semantic = replayed_round_trip(building, "CORRIDOR OUEST", "CORRIDOR EST", "semantic")
    # the oracle for A*: there and back is twice the one A* path between the two interior points, give or
    # take the start cell (the robot starts where it can turn, not at the interior point)
    site = Site(building)
    twin = digital_twin(site, building.space("CORRIDOR OUEST"), localization="truth")
    one_way = plan_basic(twin.runtime.obstacles.planning(keepout=False), twin.simulator.true_pose().xy,
                         building.space("CORRIDOR EST").interior_point).length_m
    assert basic["distance_m"] == pytest.approx(2 * one_way, rel=0.05)
    assert basic["return_new_rooms"] == []  # A* comes back the way it went
    assert semantic["return_new_rooms"]  # the semantic planner comes back through a room not seen
    free = float((~(twin.grid.occupied | twin.grid.unknown)).sum()) * twin.grid.frame.resolution_m ** 2
    for r in (basic, semantic):
        assert 0 < r["explored_area_m2"] <= free
        assert r["area_per_m"] == pytest.approx(r["explored_area_m2"] / r["distance_m"])
    assert semantic["return_new_area_m2"] > basic["return_new_area_m2"]


def test_the_storey_sweep_scores_each_goal_room_in_both_modes_and_draws_them(tmp_path):
    from bimnav.experiments.coverage import MIN_AREA_M2, _plot_storey, _storey_summary, storey_round_trips
    from bimnav.experiments.report import demo_model

    building = demo_model(tmp_path)
    start = building.space("CORRIDOR OUEST")
    pairs = storey_round_trips(building, start.id, goals=2)
    rooms = [s for s in building.spaces_on(start.storey or "") if s.id != start.id and s.area_m2 >= MIN_AREA_M2]
    assert [p["goal"] for p in pairs] == [s.label for s in rooms[:2]]
    summary = _storey_summary(pairs)
    scored = [p for p in pairs if p["basic"]["ok"] and p["semantic"]["ok"]]
    assert summary["scored"] == len(scored) and summary["area_per_m_gain"]["n"] == len(scored)
    gains = [p["semantic"]["area_per_m"] - p["basic"]["area_per_m"] for p in scored]
    assert summary["area_per_m_gain"]["mean"] == pytest.approx(np.mean(gains))
    assert summary["semantic_more_per_m"] == sum(g > 0 for g in gains)
    _plot_storey(pairs, tmp_path / "storey.png", "two goals")
    assert (tmp_path / "storey.png").read_bytes()[:4] == b"\x89PNG"
