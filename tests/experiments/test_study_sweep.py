"""The study's sensitivity sweep, computed from the runs already made, against a hand computation."""

from __future__ import annotations

import pytest

from bimnav.experiments.study_sim import OperatorModel
from bimnav.experiments.study_sweep import sensitivity


def _run(participant: int, mode: str, think: float, drive: float, mean: float, legs=()) -> dict:
    return {"participant": f"p{participant}", "mode": mode, "think_s": think, "drive_s": drive,
            "think_mean_s": mean, "completion_time_s": think + drive, "finished": True, "legs": list(legs)}


def test_the_study_sweep_moves_table_3_as_a_hand_computation_says():
    def leg(crossed, noticed, t):
        return {"crossed": crossed, "noticed": noticed, "think_s": 0.0, "drive_s": t}

    # two operators; semantic thinks 30 s less and drives 100 s more than basic
    runs = [_run(0, "semantic", 50, 500, 4.0), _run(0, "basic", 80, 400, 4.0, [leg(True, True, 150), leg(True, False, 90)]),
            _run(1, "semantic", 70, 520, 5.0), _run(1, "basic", 100, 420, 5.0, [leg(True, False, 90), leg(False, False, 60)])]
    model = OperatorModel(notice_hazard_p=0.5, retry_p=0.25)
    sweep = sensitivity(runs, model)
    think = sweep["think_scale"]
    at = dict(zip(think["x"], think["y"]))
    assert at[1.0]["mean"] == pytest.approx(70.0)  # (−30 + 100), both operators
    assert at[2.0]["mean"] == pytest.approx(40.0)  # 2·(−30) + 100
    assert think["break_even"] == pytest.approx(100 / 30)
    retry = dict(zip(sweep["retry_p"]["x"], sweep["retry_p"]["y"]))
    # 0.75 more retry probability: 0.75 · 5 legs (four rooms and back) · 2 decisions · the operator's mean
    assert retry[1.0]["mean"] == pytest.approx(70.0 - 0.75 * 5 * 2 * 4.5)
    slip = dict(zip(sweep["semantic_slip_p"]["x"], sweep["semantic_slip_p"]["y"]))
    assert slip[0.5]["mean"] == pytest.approx(70.0 + 0.5 * 5 * 2 * 4.5)
    notice = sweep["notice_hazard_p"]
    assert notice["detour_extra_s"] == pytest.approx(150 - 90)  # noticed legs against direct ones
    at = dict(zip(notice["x"], notice["y"]))
    # operator 0: 2 crossing legs, 1 noticed; operator 1: 1 crossing, 0 noticed. At p = 1 basic gains
    # (2 − 1)·60 and (1 − 0)·60 s, so semantic − basic falls by 60 s for each
    assert at[1.0]["mean"] == pytest.approx(70.0 - 60.0)
    assert dict(zip(notice["x"], notice["crossing_runs"]))[0.5] == pytest.approx(((1 - 0.25) + (1 - 0.5)) / 2)
