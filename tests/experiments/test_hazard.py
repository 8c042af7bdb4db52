"""Paper Fig. 11 as bimnav reproduces it, on the demo building and Office_A: the semantic planner
keeps out of the construction zone, A* does not."""

from __future__ import annotations

import json

import pytest

from bimnav.experiments.hazard import run_hazard_experiment

pytestmark = pytest.mark.slow  # whole simulated missions


@pytest.fixture
def office_a():
    from conftest import shared_ifc

    return shared_ifc("Office_A_20110811.ifc")


def test_the_semantic_planner_keeps_out_of_the_construction_zone_and_a_star_does_not(tmp_path, office_a):
    summary = run_hazard_experiment(tmp_path, office_a=office_a, seeds=2)
    assert set(summary["buildings"]) == {"demo", "office_a"}
    for key, b in summary["buildings"].items():
        runs = b["runs"]
        assert b["hazard"] is not None
        assert all(r["outcome"] == "SUCCEEDED" and r["collisions"] == 0 for r in runs.values()), key
        assert runs["semantic+hazard"]["hazard_crossings"] == 0 and b["hazard"] not in runs["semantic+hazard"]["rooms"]
        assert runs["basic+hazard"]["hazard_crossings"] >= 1  # geometry alone walks through it
        assert runs["basic"]["rooms"] == runs["basic+hazard"]["rooms"]  # A* does not even see it
        assert (tmp_path / f"hazard_{key}_hazard.png").stat().st_size > 10_000
    assert summary["buildings"]["demo"]["hazard"] == "HALL CENTRAL"  # the paper's Fig. 11 scenario
    for key, b in summary["buildings"].items():  # the zone driven with on seeds 0-1: seed 0's runs first
        crossings = b["crossings_over_seeds"]
        assert b["seeds"] == [0, 1] and crossings["semantic"] == [0, 0] and all(crossings["basic"]), key
        assert crossings["basic"][0] == b["runs"]["basic+hazard"]["hazard_crossings"]
    assert [row["agrees"] for row in summary["headline"]] == ["yes", "yes"]
    assert "semantic crossed on 0/2 seeds, A* on 2/2" in summary["headline"][0]["bimnav"]
    assert "beside ours" in (tmp_path / "hazard.md").read_text()
    assert json.loads((tmp_path / "summary.json").read_text()) == json.loads(json.dumps(summary))
