"""The change report scored against a series' truth: the matching rule on hand-made items (the answer written
out), and end to end: a 3-run as-built series of the demo surveyed run after run in one site state, the
change report between consecutive runs against the series' truth.json (precision and recall at least 0.9)."""

from __future__ import annotations

import json

import pytest

from bimnav.experiments.survey_changes import matches, score, survey_series
from bimnav.ifc.demo import write_demo_building
from bimnav.ifc.demo_series import write_demo_series

PALLETS = "POLYGON ((0 0, 1.2 0, 1.2 1, 0 1, 0 0))"
FACE = "POLYGON ((1.1 0, 1.3 0, 1.3 1, 1.1 1, 1.1 0))"  # the lidar's view of one face, 0 m from PALLETS
ELSEWHERE = "POLYGON ((5 5, 6 5, 6 6, 5 6, 5 5))"


def _item(kind, status, element=None, footprint=PALLETS):
    return {"kind": kind, "status": status, "element": element, "footprint_wkt": footprint, "room": None}


def test_a_change_matches_by_its_model_element_or_else_by_place():
    assert matches(_item("new_element", "new", "new-7", FACE), _item("new_element", "new"))
    assert not matches(_item("new_element", "new", "new-7", ELSEWHERE), _item("new_element", "new"))
    assert not matches(_item("new_element", "resolved", "new-7", FACE), _item("new_element", "new"))
    assert matches(_item("wall_not_built", "resolved", "W1", ELSEWHERE), _item("wall_not_built", "resolved", "W1"))
    assert not matches(_item("wall_not_built", "resolved", "W2"), _item("wall_not_built", "resolved", "W1"))
    assert matches(_item("door_closed", "new", "D04"), _item("door_blocked", "new", "D04"))  # either: unusable
    assert not matches(_item("door_closed", "new", "D05"), _item("door_blocked", "new", "D04"))


def test_precision_and_recall_count_the_new_and_resolved_items_over_the_run_pairs():
    truth = [{"since": 1, "until": 2, "changes": [_item("new_element", "new"), _item("wall_not_built", "new", "W1")]},
             {"since": 2, "until": 3, "changes": []}]
    reports = [{"since": 1, "until": 2, "changes": [_item("new_element", "new", "new-1", FACE),
                                                    _item("new_element", "new", "new-2", PALLETS),
                                                    _item("room_not_seen", "new", footprint=None)]},
               {"since": 2, "until": 3, "changes": [_item("new_element", "still", "new-1", FACE),
                                                    _item("extra_partition", "new", footprint=ELSEWHERE)]}]
    result = score(truth, reports)
    # two faces of the pallets, both right; a partition where nothing changed, wrong; the wall missed
    assert (result["reported"], result["correct"], result["known"], result["recalled"]) == (3, 2, 2, 1)
    assert result["precision"] == pytest.approx(2 / 3) and result["recall"] == 0.5
    assert [m["kind"] for m in result["missed"]] == ["wall_not_built"]
    assert [(w["kind"], w["until"]) for w in result["wrong"]] == [("extra_partition", 3)]
    assert score([{"since": 1, "until": 2, "changes": []}], [{"since": 1, "until": 2, "changes": []}])["precision"] == 1.0
    with pytest.raises(ValueError, match="no change report for runs 2 → 3"):
        score(truth, reports[:1])


@pytest.mark.slow  # three whole-floor surveys
def test_the_change_report_finds_the_series_changes(tmp_path):
    """Seed 2's 3-run series, where every kind of change comes and goes: a partition and pallets against a
    door new, then the door cleared and the wall put up, pallets delivered and moved. The 5-run series of
    several seeds and the unchanged series are the experiment's (``bimnav experiment survey-changes``); that
    a pair of runs in one world reports nothing new, the three surveys' test
    (tests/app/services/test_changes.py)."""
    design = write_demo_building(tmp_path / "design.ifc")
    truth = json.loads(write_demo_series(tmp_path / "series", runs=3, seed=2).read_text())
    kinds = {(c["kind"], c["status"]) for pair in truth["changes"] for c in pair["changes"]}
    assert kinds >= {("wall_not_built", "resolved"), ("extra_partition", "new"), ("door_blocked", "new"),
                     ("door_blocked", "resolved"), ("new_element", "new"), ("new_element", "resolved")}
    found = survey_series(design, tmp_path / "series", seed=2)
    assert found["known"] >= 10
    assert found["precision"] >= 0.9 and found["recall"] >= 0.9, (found["missed"], found["wrong"])
    assert all(s["collisions"] == 0 and s["outcome"] == "SUCCEEDED" for s in found["surveys"]), found["surveys"]
