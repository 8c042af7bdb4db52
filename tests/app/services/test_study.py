"""The user study's analysis: Table 2 (clicks per minute) and Table 3 (semantic − basic per participant)
checked against sums done by hand, the exact Wilcoxon test by enumerating the signs, and the log read back
as it was written."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import stats

from bimnav.app.services.study import StudyLog, analyze, format_tables, read_log
from bimnav.errors import BimnavError

# (participant, mode) -> (completion time s, explored m², clicks by control)
RUNS = {
    ("P1", "semantic"): (60.0, 40.0, {"room": 3, "go": 1}), ("P1", "basic"): (120.0, 30.0, {"map": 10}),
    ("P2", "semantic"): (30.0, 42.0, {"room": 2}), ("P2", "basic"): (90.0, 35.0, {"map": 6, "go": 3}),
    ("P3", "semantic"): (45.0, 39.0, {"room": 1, "go": 2}), ("P3", "basic"): (100.0, 33.0, {"map": 12}),
    ("P4", "semantic"): (50.0, 41.0, {"room": 4}), ("P4", "basic"): (150.0, 31.0, {"map": 9}),
}


def _log() -> StudyLog:
    log = StudyLog()
    for (person, mode), (time_s, area, clicks) in RUNS.items():
        t = 0.0
        for name, n in clicks.items():
            for _ in range(n):
                t += 1.0
                log.click(person, mode, t, name)
        log.result(person, mode, time_s, "completion_time_s", time_s)
        log.result(person, mode, time_s, "explored_area_m2", area)
        log.result(person, mode, time_s, "hazard_crossings", 0)
    return log


def _rows(log: StudyLog) -> list[dict]:
    return [dict(zip(("participant", "mode", "t_s", "kind", "name", "value"), row)) for row in log.rows]


def test_table_2_is_the_clicks_per_minute_of_each_run_averaged_over_participants():
    table2 = analyze(_rows(_log()))["table2_clicks_per_minute"]
    for mode in ("semantic", "basic"):
        runs = [(t, c) for (_, m), (t, _, c) in RUNS.items() if m == mode]
        for kind in ("room", "go", "map", "all"):
            rates = [(sum(c.values()) if kind == "all" else c.get(kind, 0)) / (t / 60) for t, c in runs]
            mean = sum(rates) / len(rates)
            sd = math.sqrt(sum((r - mean) ** 2 for r in rates) / (len(rates) - 1))
            assert table2[mode][kind]["mean"] == pytest.approx(mean) and table2[mode][kind]["sd"] == pytest.approx(sd)


def _exact_wilcoxon_p(differences: list[float]) -> float:
    """Two-sided exact p of the signed-rank test: every assignment of signs to the ranks, counted."""
    ranks = stats.rankdata(np.abs(differences))
    observed = sum(r for r, d in zip(ranks, differences) if d > 0)
    n = len(ranks)
    low = min(observed, n * (n + 1) / 2 - observed)
    sums = [sum(r for r, s in zip(ranks, signs) if s) for signs in itertools.product((0, 1), repeat=n)]
    return min(1.0, 2 * sum(s <= low for s in sums) / len(sums))


def test_table_3_is_each_participant_s_difference_with_its_tests():
    table3 = analyze(_rows(_log()))["table3_differences"]
    people = ("P1", "P2", "P3", "P4")
    for metric, column in (("completion_time_s", 0), ("explored_area_m2", 1)):
        d = [RUNS[p, "semantic"][column] - RUNS[p, "basic"][column] for p in people]
        entry = table3[metric]
        assert entry["participants"] == 4 and entry["mean_difference"] == pytest.approx(sum(d) / 4)
        assert entry["mean_semantic"] == pytest.approx(sum(RUNS[p, "semantic"][column] for p in people) / 4)
        assert entry["wilcoxon_p"] == pytest.approx(_exact_wilcoxon_p(d))
        mean, sd = np.mean(d), np.std(d, ddof=1)
        t = mean / (sd / math.sqrt(4))
        assert entry["paired_t_p"] == pytest.approx(2 * stats.t.sf(abs(t), df=3))
    assert "wilcoxon_p" not in table3["hazard_crossings"]  # no difference to test
    assert "no difference to test" in format_tables(analyze(_rows(_log())))


def test_a_run_without_a_completion_time_is_counted_apart():
    log = _log()
    log.result("P5", "semantic", 10.0, "explored_area_m2", 5.0)
    analysis = analyze(_rows(log))
    assert analysis["runs"] == 8 and analysis["participants"] == 4 and analysis["unfinished_runs"] == {"semantic": 1}
    assert "Runs not finished" in format_tables(analysis)


def test_the_log_reads_back_as_written_formula_like_names_included(tmp_path):
    log = _log()
    log.click("P1", "semantic", 2.5, "=HYPERLINK(x)")
    (tmp_path / "log.csv").write_text(log.csv(), encoding="utf-8")
    assert "'=HYPERLINK(x)" in (tmp_path / "log.csv").read_text()  # inert in a spreadsheet
    rows = read_log(tmp_path / "log.csv")
    assert [(r["participant"], r["mode"], r["t_s"], r["kind"], r["name"], r["value"]) for r in rows] == [
        (p, m, float(t), k, n, float(v)) for p, m, t, k, n, v in log.rows]


@pytest.mark.parametrize(("body", "message"), [
    ("P1,semantic,1,jump,room,1\n", "line 2: kind must be click or result, got 'jump'"),
    (",semantic,1,click,room,1\n", "line 2: participant is empty"),
    ("P1,semantic,1,click,room,inf\n", "line 2: value is not a finite number"),
    ("", "the study log has no rows"),
])
def test_a_broken_log_names_its_line(tmp_path, body, message):
    (tmp_path / "log.csv").write_text("participant,mode,t_s,kind,name,value\n" + body)
    with pytest.raises(BimnavError, match=message):
        read_log(tmp_path / "log.csv")
