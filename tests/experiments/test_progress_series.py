"""The progress experiment's scores on a schedule small enough to work out by hand (the answers written
out): each verdict against the week's truth, per state; the tasks' % complete errors against the truth on
the same definition (the length built of the walls and columns a survey measures, seen or not), against the
truth of the elements seen, and from the share of all the task's elements built, by count; and the
section's table and figures over two seeds. The surveys of the weekly series themselves run in ``bimnav
experiment progress`` (docs/progress.md has its numbers) and, one week, in tests/cli/test_progress.py."""

from __future__ import annotations

from datetime import datetime

import pytest
from shapely.geometry import box

from bimnav.app.services.progress import progress
from bimnav.building import Building, Column, Wall
from bimnav.building.schedule import Schedule, Task
from bimnav.experiments.progress_series import rates, score_week, write_progress_section

SCHEDULE = Schedule("s", "Planning", (
    Task("P", "Gros oeuvre", identification="P"),
    Task("A", "Murs", datetime(2026, 3, 2, 9), datetime(2026, 3, 6, 17), "P", ("w1", "w2", "w3", "w4"), "A"),
    Task("B", "Poteaux", datetime(2026, 3, 9, 9), datetime(2026, 3, 13, 17), "P", ("c1", "c2"), "B"),
    Task("D", "Portes", datetime(2026, 3, 16, 9), datetime(2026, 3, 20, 17), None, ("d1",), "D"),
), classes={"w1": "IfcWall", "w2": "IfcWall", "w3": "IfcWall", "w4": "IfcWall", "c1": "IfcColumn",
            "c2": "IfcColumn", "d1": "IfcDoor"})
WALLS = tuple(Wall(w, w, None, box(0.0, y, x, y + 0.2), 0.0, 3.0, ("Concrete",), False)
              for w, x, y in (("w1", 4.0, 0.0), ("w2", 2.0, 1.0), ("w3", 2.0, 2.0), ("w4", 1.0, 3.0)))
# c1 5 cm square (a survey sees it built or not at all: it counts in no %), c2 0.4 m square
COLUMNS = (Column("c1", "c1", None, box(0.0, 5.0, 0.05, 5.05), 0.0, 3.0),
           Column("c2", "c2", None, box(1.0, 5.0, 1.4, 5.4), 0.0, 3.0))
BUILDING = Building(name="B", schema="IFC4", source="", storeys=(), spaces=(), doors=(), walls=WALLS,
                    columns=COLUMNS, schedule=SCHEDULE)
TRUTH = {"week": 3, "date": "2026-03-13T17:00:00",
         "elements": [{"id": e, "state": s} for e, s in (("w1", "built"), ("w2", "built"), ("w3", "not_built"),
                                                           ("w4", "not_built"), ("c1", "built"), ("c2", "not_built"),
                                                           ("d1", "built"))],
         "tasks": [{"id": "P", "percent_complete": 50.0}, {"id": "A", "percent_complete": 50.0},
                   {"id": "B", "percent_complete": 50.0}, {"id": "D", "percent_complete": 100.0}]}
# w2 said not built wrongly, w4 not seen, c1 seen built (too thin to count in a %), d1 not judged
SEEN = {"w1": ("built", {}), "w2": ("not_built", {}), "w3": ("not_built", {}), "w4": ("not_observed", {}),
        "c1": ("built", {"one_sided": True}), "c2": ("not_built", {}), "d1": ("not_judged", {})}
RECORD = {"element_states": {e: {"state": s, "evidence": ev} for e, (s, ev) in SEEN.items()}}


def _scored() -> dict:
    run = {"run": 1, "started_s": 0.0, "finished_s": 0.0, "record": RECORD}
    return score_week(TRUTH, progress(BUILDING, run, datetime(2026, 3, 13, 17)), RECORD)


def test_each_verdict_and_each_task_s_percent_is_scored_against_the_week_s_truth():
    week = _scored()
    assert (week["judged"], week["seen"]) == (6, 5)  # not d1: a door is not judged; not w4: not seen
    assert week["counts"] == {"built->built": 2, "built->not_built": 0, "not_built->built": 1,
                              "not_built->not_built": 2}
    assert week["observed"] == {"wall/built": [3, 3], "wall/not_built": [2, 3], "mullion/built": [0, 0],
                                "mullion/not_built": [0, 0]}  # [seen, judged]: w4 not observed
    assert week["wrong"] == [{"id": "w2", "class": "IfcWall", "said": "not_built", "truth": "built"}]
    tasks = {t["id"]: t for t in week["tasks"]}
    assert set(tasks) == {"P", "A", "B"}  # D has no % from a survey
    # A: 4 m of w1, w2, w3 (8 m) said built: 50 %; its truth 6 m of its 9 m (66.7 %); of the 8 m seen, 6 m
    # (75 %); 2 of its 4 elements built (50 %)
    assert tasks["A"]["error"] == pytest.approx(16.67, abs=0.01) and tasks["A"]["basis"] == "extrapolated"
    assert (tasks["A"]["error_judged"], tasks["A"]["error_count"]) == (25.0, 0.0)
    # B: c2 alone counts (c1 is too thin): 0 %, which its truth is; c1 and c2 by count, 50 %
    assert (tasks["B"]["error"], tasks["B"]["error_judged"], tasks["B"]["error_count"]) == (0.0, 0.0, 50.0)
    # P: 4 m of the 8.4 m seen (47.6 %); its truth 6 m of 9.4 m (63.8 %); 6 m of the 8.4 m seen (71.4 %)
    assert tasks["P"]["percent_complete"] == 47.6
    assert tasks["P"]["error"] == pytest.approx(100 * 6 / 9.4 - 47.6)
    assert tasks["P"]["error_judged"] == pytest.approx(100 * 6 / 8.4 - 47.6)


def test_the_rates_pool_the_weeks_and_the_section_gives_them_over_the_seeds(tmp_path):
    week = _scored()
    pooled = rates([week, week])
    assert (pooled["precision_built"], pooled["precision_not_built"]) == (1.0, pytest.approx(2 / 3))
    assert (pooled["recall_built"], pooled["recall_not_built"]) == (pytest.approx(2 / 3), 1.0)
    assert (pooled["seen_share"], pooled["verdicts"], pooled["tasks"], pooled["tasks_within"]) == (5 / 6, 10, 6, 2)
    assert pooled["max_task_error"] == pytest.approx(16.67, abs=0.01) and pooled["max_task_error_count"] == 50.0
    seed_0 = week | {"outcome": "SUCCEEDED", "collisions": 0, "report_tasks": [
        {"id": "A", "identification": "A", "percent_complete": 33.3, "planned_percent": 100.0}]}
    seed_1 = seed_0 | {"counts": {"built->built": 2, "built->not_built": 0, "not_built->built": 0,
                                  "not_built->not_built": 3}, "wrong": []}  # w2 said built
    truth = {"weeks": [{"week": 3, "tasks": [{"id": "A", "percent_complete": 50.0, "planned_percent": 100.0}]}]}
    summary = write_progress_section(tmp_path, {0: [seed_0], 1: [seed_1]}, truth)
    assert summary["figures"]["precision_not_built"]["n"] == 2
    assert summary["figures"]["precision_not_built"]["worst"] == pytest.approx(2 / 3)  # seed 0's
    text = (tmp_path / "progress.md").read_text(encoding="utf-8")
    assert "| precision, said not built | 0.833 [0.667, 1.000], worst 0.667 (N = 2) |" in text
    assert "Seen: 6 of the 6 walls and columns built, 4 of the 6 not yet built" in text
    assert "(verdicts.png)" in text and "(tasks.png)" in text
    assert (tmp_path / "verdicts.png").stat().st_size > 0 and (tmp_path / "tasks.png").stat().st_size > 0
    assert (tmp_path / "summary.csv").read_text().splitlines()[1] == "0,3,6,5,1,3,1,16.7"


def test_office_a_s_cases_are_a_table_after_the_series(tmp_path):
    from bimnav.experiments.progress_series import write_office_table

    (tmp_path / "progress.md").write_text("# the series\n", encoding="utf-8")
    case = {"seed": 0, "outcome": "SUCCEEDED", "counts": {"built->built": 208, "not_built->not_built": 17,
                                                         "built->not_built": 2, "not_observed->built": 247,
                                                         "not_observed->not_built": 3},
            "behind": ["Level 1", "Level 1 – cloisons sud-est"],
            "tasks": [{"error": 2.0}, {"error": None}, {"error": 7.5}]}  # a task not measured: no error
    write_office_table(tmp_path, [case])
    text = (tmp_path / "progress.md").read_text(encoding="utf-8")
    assert text.startswith("# the series\n") and "## Office_A" in text
    assert "| 0 | SUCCEEDED | 208 | 17 | 2 | 0 | 247 / 3 | 1/2 (7.5) | Level 1, Level 1 – cloisons sud-est |" in text
