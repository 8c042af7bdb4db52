"""Beyond the paper, the active survey's bookkeeping: which beacon calibrates which, the spread over
seeds, the rows of the section, and the shared real logs against the paper's plain method."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.experiments.uwb_survey import (
    BEACON_IDS,
    across_seeds,
    real_logs,
    real_logs_section,
    reference_beacon,
    seeds_section,
    survey_row,
)


def test_a_survey_never_calibrates_on_the_beacon_it_surveys():
    assert BEACON_IDS == ("A1", "A2", "A3", "A4")
    assert {b: reference_beacon(b) for b in BEACON_IDS} == {"A1": "A2", "A2": "A3", "A3": "A2", "A4": "A2"}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_spread_over_seeds_is_the_median_its_worst_and_an_interval_about_it(seed):
    values = list(np.random.default_rng(seed).gamma(2.0, 0.05, 9))
    s = across_seeds(values)
    assert s["n"] == 9 and s["median"] == float(np.median(values)) and s["worst"] == max(values)
    low, high = s["ci95"]
    assert min(values) <= low <= s["median"] <= high <= max(values)
    assert across_seeds(values) == s  # seeded: the same interval each time


def test_the_rows_say_what_each_survey_did():
    done = {"id": "A1", "phase": "done", "error_m": 0.0612, "windows": 14, "sim_time_s": 181.4, "collisions": 0}
    failed = {"id": "A4", "phase": "failed", "reason": "no way | round", "sim_time_s": 400.0, "collisions": 1}
    assert survey_row(done) == "| A1 | done | 0.061 | 14 | 181 | 0 |"
    assert survey_row(failed).startswith("| A4 | failed: no way \\| round | – | – | 400 | 1 |")
    table = {"calibrated/A1": {"beacon": "A1", "bias": "calibrated", "done": 2, "runs": 2, "within_0_15_m": 1,
                               "median": 0.1, "ci95": [0.05, 0.2], "worst": 0.2},
             "estimated/A1": {"beacon": "A1", "bias": "estimated", "done": 0, "runs": 2, "within_0_15_m": 0}}
    text = seeds_section({"seeds": [0, 1], "per_beacon": table})
    assert "seeds 0–1" in text and "| A1 | calibrated | 2/2 | 1/2 | 0.100 | 0.050–0.200 | 0.200 |" in text
    assert "| A1 | estimated | 0/2 | 0/0 | – | – | – |" in text
    assert real_logs_section({}) == ""


@pytest.mark.slow
def test_bimnav_places_every_anchor_of_the_real_logs_better_than_the_plain_fit_on_average():
    from conftest import ROOT

    root = ROOT.parent / "shared" / "uwb"
    assert (root / "rcv_uwb" / "ranges.csv").exists(), f"the shared UWB logs are not at {root}"
    logs = real_logs(root)
    assert logs and all(logs.values())
    for dataset, anchors in logs.items():
        assert all(a["error_m"] is not None for a in anchors), dataset  # placed, by windows or the robust fit
        assert np.mean([a["error_m"] for a in anchors]) < np.mean([a["plain_error_m"] for a in anchors]), dataset
        assert all(-0.1 < a["bias_m"] < 0.35 for a in anchors), dataset  # a tag's TWR bias, as the logs' READMEs say
    text = real_logs_section(logs)
    assert text.count("\n| ") == 1 + sum(len(a) for a in logs.values())  # the header's rule and a row an anchor
