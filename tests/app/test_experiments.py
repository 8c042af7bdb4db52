"""The paper's experiments (Fig. 11, Fig. 12, Tables 2–3) as bimnav reproduces them, on the demo
building and Office_A; the answers are checked, not only that files appear."""

from __future__ import annotations

import json

import pytest

from bimnav.experiments.coverage import run_coverage_experiment
from bimnav.experiments.hazard import run_hazard_experiment
from bimnav.experiments.study_sim import run_study_experiment

pytestmark = pytest.mark.slow  # each experiment flies whole simulated missions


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


def test_the_semantic_return_trip_sees_more_of_the_site_than_a_star(tmp_path, office_a):
    summary = run_coverage_experiment(tmp_path, office_a=office_a, goals=0)  # the driven figure only
    for key, b in summary["buildings"].items():
        assert b["basic"]["outcomes"] == b["semantic"]["outcomes"] == ["SUCCEEDED", "SUCCEEDED"], key
        assert b["semantic"]["explored_area_m2"] > b["basic"]["explored_area_m2"] + 50, key
        # A* comes back the way it went: the rooms on the way back mirror the way out
        rooms = b["basic"]["rooms_visited"]
        assert rooms == rooms[::-1], key
        assert (tmp_path / f"coverage_{key}.png").exists()


def test_simulated_operators_reproduce_the_tables_and_say_they_are_not_people(tmp_path, capsys):
    summary = run_study_experiment(tmp_path, operators=2)
    analysis = summary["analysis"]
    table2 = analysis["table2_clicks_per_minute"]
    assert table2["basic"]["all"]["mean"] > table2["semantic"]["all"]["mean"]
    assert table2["semantic"]["map_click"]["mean"] == 0 and table2["basic"]["room_select"]["mean"] == 0
    assert summary["runs_crossing_hazard"]["semantic"] == 0
    rule = summary["sensitivity"]["detour_rule"]  # the basic runs driven again with the other detour rule
    assert rule["rules"] == ["route", "shortest"] and all(rule[r]["difference_s"]["n"] == 2 for r in rule["rules"])
    assert rule["route"]["difference_s"] == summary["completion_difference_s"]  # the model's rule: Table 3 itself
    assert analysis["table3_differences"]["hazard_crossings"]["mean_semantic"] == 0
    text = (tmp_path / "study.md").read_text()
    assert "not people" in text and "Table 2" in text
    assert "(study_tables.png)" in text and (tmp_path / "study_tables.png").read_bytes()[:4] == b"\x89PNG"
    # the log is the GUI's format: the CLI prints the same tables from it
    from bimnav.app.cli import main
    from bimnav.app.study import format_tables

    capsys.readouterr()
    assert main(["study", "analyze", str(tmp_path / "study_simulated.csv")]) == 0
    assert format_tables(analysis) in capsys.readouterr().out


def test_a_basic_operator_who_notices_the_red_room_keeps_out_of_it_by_either_detour_rule(tmp_path):
    # the way round from BUREAU 201 to SALLE DE REUNION needs two points (CORRIDOR NORD, CORRIDOR
    # EST): one point in the first corridor still leaves a straight A* line through the hall
    from bimnav.experiments import study_sim
    from bimnav.experiments.report import demo_model
    from bimnav.app.study import StudyLog

    building = demo_model(tmp_path)
    runs = {rule: study_sim.operator_run(building, "basic", 0, StudyLog(), seed=0, model=study_sim.OperatorModel(
        notice_hazard_p=1.0, detour=rule)) for rule in ("route", "shortest")}
    for rule, run in runs.items():
        assert run["hazard_crossings"] == 0, rule  # the runtime's count, from where the robot really drove
        assert run["explored_area_m2"] > 0 and run["finished"], rule
        assert any(leg["noticed"] for leg in run["legs"]), rule
    # the shortest way round is shorter than the semantic route's rooms (192 m against 310 m over the
    # task's legs, the report's leg table): the detoured legs drive less
    assert runs["shortest"]["distance_m"] < runs["route"]["distance_m"] - 20


@pytest.mark.slow
def test_missions_between_random_rooms_of_real_floors_succeed_where_the_grid_joins_them(tmp_path):
    """Issue #25's experiment, small: a random pair per building (the demo, Office_A, AC11, duplex, and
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


def test_the_missions_section_is_the_same_on_two_processes_as_on_one(tmp_path):
    from bimnav.experiments import parallel
    from bimnav.experiments.missions import run_missions_experiment
    from bimnav.experiments.report import demo_model

    demo = demo_model(tmp_path)
    cases = [("demo", demo.name, demo)]
    alone = run_missions_experiment(tmp_path / "one", pairs=1, seeds=(0, 1), cases=cases)
    with parallel.workers(2):  # a run on each
        spread = run_missions_experiment(tmp_path / "two", pairs=1, seeds=(0, 1), cases=cases)
    assert spread == alone and alone["buildings"]["demo"]["runs"] == 2
    assert (tmp_path / "one" / "missions.md").read_text() == (tmp_path / "two" / "missions.md").read_text()
