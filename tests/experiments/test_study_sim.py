"""The simulated operators: a basic-mode operator's detours, and a leg that times out."""

from __future__ import annotations

import dataclasses

import pytest


@pytest.mark.slow
def test_a_basic_operator_who_notices_the_red_room_keeps_out_of_it_by_either_detour_rule(tmp_path):
    # the way round from BUREAU 201 to SALLE DE REUNION needs two points (CORRIDOR NORD, CORRIDOR
    # EST): one point in the first corridor still leaves a straight A* line through the hall
    from bimnav.app.services.study import StudyLog
    from bimnav.experiments import study_sim
    from bimnav.experiments.report import demo_model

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


def test_a_leg_that_times_out_is_not_logged_as_a_finished_run(tmp_path, monkeypatch):
    """Two seconds of robot time a leg: at most 1.6 m at the Jackal's 0.8 m/s, and BUREAU 201 is some
    20 m from CORRIDOR OUEST, so no room is reached (the last leg, back to where it still stands, is)."""
    from bimnav.app.services.study import StudyLog, analyze, format_tables
    from bimnav.experiments import study_sim
    from bimnav.experiments.report import demo_model

    monkeypatch.setattr(study_sim, "TASK", dataclasses.replace(study_sim.TASK, limit_s=2.0))
    log = StudyLog()
    run = study_sim.operator_run(demo_model(tmp_path), "semantic", 0, log, seed=0, localization="truth")
    assert not run["finished"]
    assert [reason.split(":")[0] for reason in run["failed_legs"]] == list(study_sim.TASK.visit)
    assert all("FAILED" in reason for reason in run["failed_legs"])
    results = {row[4]: row[5] for row in log.rows if row[3] == "result"}
    assert "completion_time_s" not in results and results["failed_legs"] == len(study_sim.TASK.visit)
    rows = [dict(zip(("participant", "mode", "t_s", "kind", "name", "value"), row)) for row in log.rows]
    analysis = analyze(rows)
    assert analysis["runs"] == 0 and analysis["unfinished_runs"] == {"semantic": 1}
    assert "Runs not finished" in format_tables(analysis)
