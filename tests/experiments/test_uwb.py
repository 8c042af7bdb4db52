"""The simulated test-room survey (paper Table 1 / Fig. 9) beats the paper's errors; Table 1's row of
the report's first table."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import bimnav_process


@pytest.mark.slow
def test_the_test_room_survey_locates_every_beacon_better_than_the_paper(tmp_path):
    out = bimnav_process("experiment", "uwb", "--out", tmp_path / "report", "--seeds", "1", "--sweep-draws", "1",
                         "--json", timeout=3600)
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert json.loads(out.stdout) == summary  # --json prints what the report keeps
    located = [b for b in summary["beacons"] if b["found"]]
    assert len(located) == 3  # A2 calibrates the device bias; A1, A3, A4 are found
    assert all(b["detections"] >= 18 for b in located)
    # on the robot's own estimate, as the paper's robot had, the survey beats the paper's 0.119 /
    # 0.115 m, and by a margin: 0.08 m per axis …
    assert summary["localization"] == "bridge" and 0.01 < summary["pose_rmse_m"] < 0.1  # not the truth
    assert summary["mean_error_x_m"] <= 0.08 and summary["mean_error_y_m"] <= 0.08
    assert abs(summary["bias_m"] - 0.2) < 0.05
    # Table 1's row of the report's first table, over the seeds run (here one: no interval)
    table1 = summary["table1_seeds"]
    assert table1["seeds"] == [0] and table1["x"]["mean"] == summary["mean_error_x_m"] and table1["x"]["n"] == 1
    assert [row["agrees"] for row in summary["headline"]] == ["yes: a smaller error than the paper's on every seed"] * 2
    assert [row["paper"] for row in summary["headline"]] == ["0.119 m", "0.115 m"]
    # … and on the simulator's true poses it does better still: localization's share of the error
    on_truth = summary["on_true_poses"]
    assert on_truth["mean_error_x_m"] <= 0.05 and on_truth["mean_error_y_m"] <= 0.05
    assert abs(on_truth["bias_m"] - 0.2) < 0.03  # the simulator's device bias
    for beacon in located:  # every estimate falls in the room the beacon stands in
        assert beacon["room"] == "SALLE D'ESSAI"
        assert np.hypot(*(np.array(beacon["mean_estimate"]) - beacon["truth"][:2])) < 0.3
    # beyond the paper: each beacon found by the active survey, from the corridor, on the estimate
    survey = summary["active_survey"]
    assert [r["id"] for r in survey] == ["A1", "A2", "A3", "A4"] and all(r["phase"] == "done" for r in survey)
    assert all(r["error_m"] < 0.15 and r["collisions"] == 0 and not r["bias_estimated"] for r in survey)
    # the surveys over seeds (here seed 0 only, the experiment's default is 0-9): both ways of the bias
    seeds = summary["survey_seeds"]
    assert seeds["seeds"] == [0] and len(seeds["per_beacon"]) == 8
    assert all(abs(b - 0.2) < 0.03 for b in seeds["calibration_m"].values())  # uwb-calibrate's way
    assert all(r["done"] == 1 and r["median"] <= r["ci95"][1] for r in seeds["per_beacon"].values())
    # the real logs, where they are here: every anchor placed, on average better than the paper's plain LS
    for anchors in summary["real_logs"].values():
        assert all(a["error_m"] is not None for a in anchors)
        assert np.mean([a["error_m"] for a in anchors]) < np.mean([a["plain_error_m"] for a in anchors])
    assert (tmp_path / "report" / "uwb_fig9.png").read_bytes()[:4] == b"\x89PNG"
    # the radio model's sweep: at the model's own numbers the headline holds, and the report says where not
    sweep = summary["sensitivity"]
    assert sweep["draws"] == 1  # --sweep-draws
    for name in ("uwb_noise_m", "nlos_bias_scale", "nlos_share", "uwb_outlier_p"):
        at_model = next(p for p in sweep[name]["points"] if p["value"] == sweep[name]["default"])
        assert at_model["holds"], name
    assert sweep["uwb_noise_m"]["stops_holding"] is not None and sweep["uwb_outlier_p"]["stops_holding"] is not None
    assert "Where the headline stops holding" in (tmp_path / "report" / "uwb.md").read_text()
    assert (tmp_path / "report" / "uwb_sensitivity.png").read_bytes()[:4] == b"\x89PNG"
    assert "| A1 |" in (tmp_path / "report" / "uwb.md").read_text()
    # the beacons are written back into a copy of the model, and inspect lists them with their rooms
    listed = bimnav_process("inspect", tmp_path / "report" / "with_assets.ifc", "--json")
    assert listed.returncode == 0, listed.stderr
    report = json.loads(listed.stdout)
    rooms = {s["id"]: s["long_name"] for s in report["spaces"]}
    assets = {a["id"]: a for a in report["assets"]}
    assert set(assets) == {b["id"] for b in located}
    for beacon in located:
        asset = assets[beacon["id"]]
        assert rooms[asset["space"]] == "SALLE D'ESSAI"
        assert np.allclose([asset["x"], asset["y"]], beacon["mean_estimate"], atol=1e-6)
        assert asset["detections"] == beacon["detections"] and asset["detected_at"]


def test_table_1_over_seeds_agrees_with_the_paper_only_where_every_seed_beats_it():
    from bimnav.experiments.uwb import _headline, _table1_seeds

    def table(xs, ys):
        return _table1_seeds({s: {"mean_error_x_m": x, "mean_error_y_m": y} for s, (x, y) in enumerate(zip(xs, ys))})

    every = table([0.02, 0.03, 0.05], [0.04, 0.10, 0.11])  # the paper: x 0.119, y 0.115
    assert every["x"]["n"] == 3 and every["x"]["worst"] == 0.05 and every["seeds"] == [0, 1, 2]
    assert [r["agrees"] for r in _headline(every)] == ["yes: a smaller error than the paper's on every seed"] * 2
    assert "0.033 m [" in _headline(every)[0]["bimnav"] and "(N = 3)" in _headline(every)[0]["bimnav"]
    one_worse = table([0.02] * 9 + [0.2], [0.02] * 10)  # the mean's interval below 0.119, one seed above it
    assert [r["agrees"] for r in _headline(one_worse)] == ["partly: smaller on average, not on every seed",
                                                            "yes: a smaller error than the paper's on every seed"]
    missed = table([0.02, None], [0.03, None])  # a seed where no beacon was located
    assert _headline(missed)[0]["agrees"] == "no: no beacon located on 1 of 2 seeds"
    assert _headline(table([0.3, 0.4], [0.3, 0.4]))[1]["agrees"] == "no: not smaller than the paper's"


@pytest.mark.slow
def test_a_negative_number_of_sweep_draws_is_one_line_and_exit_2(tmp_path, capsys):
    from bimnav.cli import main

    assert main(["experiment", "uwb", "--out", str(tmp_path / "report"), "--sweep-draws", "-1"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "--sweep-draws must be 0 or more" in line and not (tmp_path / "report").exists()
