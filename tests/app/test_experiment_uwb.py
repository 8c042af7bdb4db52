"""The simulated test-room survey (paper Table 1 / Fig. 9) beats the paper's errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # the whole test-room survey, as a subprocess


def test_the_test_room_survey_locates_every_beacon_better_than_the_paper(tmp_path):
    out = subprocess.run([sys.executable, "-m", "bimnav", "experiment", "uwb", "--out", str(tmp_path / "report"),
                          "--seeds", "1", "--json"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert json.loads(out.stdout) == summary  # --json prints what the report keeps
    located = [b for b in summary["beacons"] if b["found"]]
    assert len(located) == 3  # A2 calibrates the device bias; A1, A3, A4 are found
    assert all(b["detections"] >= 18 for b in located)
    # on the robot's own estimate, as the paper's robot had, the survey beats the paper's 0.119 /
    # 0.115 m and meets the 0.08 m per axis …
    assert summary["localization"] == "bridge" and 0.01 < summary["pose_rmse_m"] < 0.1  # not the truth
    assert summary["mean_error_x_m"] <= 0.08 and summary["mean_error_y_m"] <= 0.08
    assert abs(summary["bias_m"] - 0.2) < 0.05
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
    assert "| A1 |" in (tmp_path / "report" / "uwb.md").read_text()
    # the beacons are written back into a copy of the model, and inspect lists them with their rooms
    listed = subprocess.run([sys.executable, "-m", "bimnav", "inspect", str(tmp_path / "report" / "with_assets.ifc"),
                             "--json"], capture_output=True, text=True, timeout=300)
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
