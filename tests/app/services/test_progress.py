"""Progress against the schedule from a run's record (bimnav.app.services.progress), on a schedule small
enough to work out by hand: per task its elements by state, its % complete (the length built of its walls and
columns seen over their length, standing for those not seen, and said so), its plan's, and whether it is
behind on the date; an element the run said nothing of is not observed when a survey looks at its kind, else
not judged; a run without states, or none, is said."""

from __future__ import annotations

from dataclasses import replace
from datetime import datetime

import pytest
from shapely.geometry import box

from bimnav.app.services.progress import progress, select_run
from bimnav.building import Building, Column, Wall
from bimnav.building.schedule import Schedule, Task
from bimnav.errors import BimnavError

SCHEDULE = Schedule("s", "Planning", (
    Task("P", "Gros oeuvre"),
    Task("A", "Murs", datetime(2026, 3, 2, 9), datetime(2026, 3, 6, 17), "P", ("w1", "w2", "w3", "w4", "s1")),
    Task("B", "Poteaux", datetime(2026, 3, 9, 9), datetime(2026, 3, 13, 17), "P", ("c1", "c2")),
    Task("D", "Portes", datetime(2026, 3, 16, 9), datetime(2026, 3, 20, 17), None, ("d1",)),
), classes={"w1": "IfcWall", "w2": "IfcWall", "w3": "IfcWall", "w4": "IfcWall", "s1": "IfcSlab",
            "c1": "IfcColumn", "c2": "IfcColumn", "d1": "IfcDoor"})

def _wall(id_: str, x1: float, y0: float, thick: float = 0.2) -> Wall:
    return Wall(id_, id_, None, box(0.0, y0, x1, y0 + thick), 0.0, 3.0, ("Concrete",), False)


# w1 4 m long, w2 and w3 2 m, w4 1 m; the columns 0.4 m square; the slab and the door: no length of theirs counts
WALLS = (_wall("w1", 4.0, 0.0), _wall("w2", 2.0, 1.0), _wall("w3", 2.0, 2.0), _wall("w4", 1.0, 3.0))
COLUMNS = tuple(Column(c, c, None, box(x, 5.0, x + 0.4, 5.4), 0.0, 3.0) for c, x in (("c1", 0.0), ("c2", 1.0)))
BUILDING = Building(name="B", schema="IFC4", source="", storeys=(), spaces=(), doors=(), walls=WALLS,
                    columns=COLUMNS, schedule=SCHEDULE)
SEEN = {"w1": "built", "w2": "built", "w3": "not_built", "c1": "not_observed", "c2": "built", "d1": "not_judged"}
RUN = {"run": 3, "started_s": 0.0, "finished_s": 0.0,
       "record": {"element_states": {e: {"state": s, "evidence": {}} for e, s in SEEN.items()}}}


def test_each_task_s_progress_is_what_its_elements_say_on_the_date():
    report = progress(BUILDING, RUN, datetime(2026, 3, 11, 9))  # Wednesday of B's week: 2 d of its 4 d 8 h
    assert report["run"] == 3 and report["date"] == "2026-03-11T09:00:00"
    states = {e["id"]: e["state"] for e in report["elements"]}
    assert states == SEEN | {"w4": "not_observed", "s1": "not_judged"}  # a wall unseen; a slab, not for a lidar
    tasks = {t["id"]: t for t in report["tasks"]}
    a, b, d, p = tasks["A"], tasks["B"], tasks["D"], tasks["P"]
    assert (a["built"], a["not_built"], a["not_observed"], a["not_judged"]) == (2, 1, 1, 1)
    # w1 and w2 (6 m) built of w1, w2, w3 seen (8 m); w4 (1 m) not seen: the 75 % stands for it too
    assert (a["percent_complete"], a["basis"], a["observed_share"], a["measured"]) == (75.0, "extrapolated", 0.889, 4)
    assert a["planned_percent"] == 100.0 and a["behind"]
    assert (b["built"], b["not_observed"], b["percent_complete"], b["planned_percent"], b["behind"]) == \
        (1, 1, 100.0, 0.0, False)  # ahead: a column up before the plan has any
    assert (b["basis"], b["observed_share"]) == ("extrapolated", 0.5)
    assert d["percent_complete"] is None and d["basis"] is None and not d["behind"]  # doors: no % from a survey
    assert (d["measured"], d["observed_share"]) == (0, None)
    # the summary task: 6.4 m built of the 8.4 m seen (w1, w2, w3, c2); the plan had 5 of its 7 elements by
    # then, and of the 8.4 m seen the 8 m of w1, w2, w3: behind
    assert (p["elements"], p["percent_complete"], p["planned_percent"], p["behind"]) == (7, 76.2, 71.4, True)
    lengths = {e["id"]: e["length_m"] for e in report["elements"]}
    assert lengths == {"w1": 4.0, "w2": 2.0, "w3": 2.0, "w4": 1.0, "c1": 0.4, "c2": 0.4, "s1": None, "d1": None}
    assert p["planned_start"] == "2026-03-02T09:00:00" and p["planned_finish"] == "2026-03-13T17:00:00"


def test_a_run_is_chosen_by_number_and_what_is_missing_is_said():
    runs = [{"run": 1}, {"run": 2}]
    assert select_run(runs, None) == {"run": 2} and select_run(runs, 1) == {"run": 1}
    with pytest.raises(BimnavError, match=r"--run 5: no survey run 5 in the site state \(its runs: 1, 2\)"):
        select_run(runs, 5)
    with pytest.raises(BimnavError, match="no survey run yet"):
        select_run([], None)
    with pytest.raises(BimnavError, match="survey run 3 has no element states"):
        progress(BUILDING, RUN | {"record": {}})
    with pytest.raises(BimnavError, match="has no construction schedule"):
        progress(Building(name="B", schema="IFC4", source="", storeys=(), spaces=(), doors=(), walls=()), RUN)


def test_each_element_s_first_sighting_built_is_the_end_of_the_first_run_that_saw_it_so():
    def run(number: int, finished_s: float, seen: dict[str, str]) -> dict:
        return {"run": number, "started_s": 0.0, "finished_s": finished_s,
                "record": {"element_states": {e: {"state": s, "evidence": {}} for e, s in seen.items()}}}

    runs = [run(1, 1000.0, {"w1": "built", "w2": "not_built"}), run(2, 2000.0, {"w1": "not_observed", "w2": "built"}),
            run(3, 3000.0, {"w1": "built", "w2": "built", "w3": "built"})]
    report = progress(BUILDING, runs[1], datetime(2026, 3, 11), runs)  # up to run 2: run 3 is not yet
    first = {e["id"]: e["first_seen_built"] for e in report["elements"]}
    assert first["w1"] == datetime.fromtimestamp(1000.0).isoformat(timespec="seconds")
    assert first["w2"] == datetime.fromtimestamp(2000.0).isoformat(timespec="seconds")
    assert first["w3"] is None and first["c1"] is None


def test_an_element_a_survey_can_only_see_built_counts_in_no_task_s_percent():
    thin = replace(BUILDING, walls=(*WALLS[:2], _wall("w3", 2.0, 2.0, thick=0.05), WALLS[3]))  # w3: a lining
    seen = {e: {"state": "built", "evidence": {}} for e in ("w1", "w2", "w3")} | {
        "w4": {"state": "not_built", "evidence": {}}}
    report = progress(thin, {"run": 1, "started_s": 0.0, "finished_s": 0.0, "record": {"element_states": seen}},
                      datetime(2026, 3, 11))
    murs = next(t for t in report["tasks"] if t["id"] == "A")
    # w1, w2 (6 m) of w1, w2, w4 (7 m), all three seen: w3, thinner than 0.1 m, may be seen built, never not
    assert (murs["built"], murs["percent_complete"], murs["basis"], murs["measured"]) == (3, 85.7, "observed", 3)


def test_a_task_starts_when_an_element_is_first_seen_built_and_finishes_when_all_it_judges_are():
    def run(number: int, finished_s: float, seen: dict[str, str]) -> dict:
        return {"run": number, "started_s": 0.0, "finished_s": finished_s,
                "record": {"element_states": {e: {"state": s, "evidence": {}} for e, s in seen.items()}}}

    runs = [run(1, 1000.0, {"c1": "built", "w1": "built", "w2": "not_built"}),
            run(2, 2000.0, {"c1": "built", "c2": "built", "w1": "built", "w2": "built", "w3": "not_observed"})]
    tasks = {t["id"]: t for t in progress(BUILDING, runs[1], datetime(2026, 3, 11), runs)["tasks"]}
    at = {s: datetime.fromtimestamp(s).isoformat(timespec="seconds") for s in (1000.0, 2000.0)}
    assert (tasks["B"]["actual_start"], tasks["B"]["actual_finish"]) == (at[1000.0], at[2000.0])  # c1, then c2
    assert (tasks["A"]["actual_start"], tasks["A"]["actual_finish"]) == (at[1000.0], None)  # w3, w4 not seen built
    assert (tasks["P"]["actual_start"], tasks["P"]["actual_finish"]) == (at[1000.0], None)
    assert (tasks["D"]["actual_start"], tasks["D"]["actual_finish"]) == (None, None)  # a door: not judged
