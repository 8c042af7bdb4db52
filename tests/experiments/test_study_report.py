"""Paper Tables 2–3 with simulated operators: the section, its tables from the click log, and that it
says they are not people."""

from __future__ import annotations

import pytest

from bimnav.experiments.study_report import run_study_experiment


@pytest.mark.slow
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
    from bimnav.app.services.study import format_tables
    from bimnav.cli import main

    capsys.readouterr()
    assert main(["study", "analyze", str(tmp_path / "study_simulated.csv")]) == 0
    assert format_tables(analysis) in capsys.readouterr().out
