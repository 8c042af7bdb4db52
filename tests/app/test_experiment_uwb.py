"""The simulated test-room survey (paper Table 1 / Fig. 9) beats the paper's errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import bimnav_process

pytestmark = pytest.mark.slow  # the whole test-room survey, as a subprocess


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
    # 0.115 m and meets the 0.08 m per axis …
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


def test_the_sweep_hears_a_drive_again_as_the_simulator_s_radio_hears_it(tmp_path):
    """The sensitivity sweep re-hears a recorded drive with the simulator's radio model written out
    again (experiments/uwb.radio_ranges): on the model's own numbers it must hear what the simulator
    does. The robot stands where A3's line of sight is blocked by the high box and the others' are not;
    per beacon the share heard and the range's excess over the true distance agree."""
    from bimnav.experiments.report import demo_model
    from bimnav.experiments.uwb import radio_geometry, radio_ranges
    from bimnav.geometry import Pose2D
    from bimnav.grid import build_occupancy_grid
    from bimnav.sim import Simulator, demo_world
    from bimnav.sim.robot import SensorSpec

    building = demo_model(tmp_path)
    world = demo_world(building, build_occupancy_grid(building), walker=False)
    simulator = Simulator(world, Pose2D(5.8, 4.6, 0.0), seed=3)
    heard: dict[str, list[float]] = {b.id: [] for b in world.beacons}
    trace: list = []
    truth = {b.id: b.position_m for b in world.beacons}
    sweeps = 0
    while simulator.time_s < 90.0:
        simulator.advance(0.1)
        ranges = simulator.uwb_ranges()
        if ranges:
            sweeps += 1
            tag = (ranges[0].tag_x_m, ranges[0].tag_y_m, ranges[0].tag_z_m)
            trace += radio_geometry(world, simulator.true_pose(), ranges[0])
            for r in ranges:
                heard[r.beacon_id].append(r.range_m - float(np.linalg.norm(np.subtract(tag, truth[r.beacon_id]))))
    rows = np.array(trace)
    blocked = {b.id: bool(rows[rows[:, 0] == i, 5].all()) for i, b in enumerate(world.beacons)}
    assert blocked == {"A1": False, "A2": False, "A3": True, "A4": False}
    again = radio_ranges(rows, tuple(truth), SensorSpec(), np.random.default_rng(0))
    for i, b in enumerate(world.beacons):
        true_range = rows[rows[:, 0] == i, 4]
        assert np.ptp(true_range) < 1e-9  # standing still: one distance
        synthetic, simulated = again[b.id][:, 3] - true_range[0], np.array(heard[b.id])
        assert abs(len(synthetic) - len(simulated)) < 0.04 * sweeps  # 5 % dropouts either way
        assert abs(np.median(synthetic) - np.median(simulated)) < 0.03, b.id
        assert abs(synthetic.mean() - simulated.mean()) < 0.05, b.id
    assert np.median(np.array(heard["A3"])) > np.median(np.array(heard["A2"])) + 0.2  # the NLOS bias shows


def test_the_radio_sweep_finds_where_the_test_room_headline_stops_holding(tmp_path, monkeypatch):
    """A short survey on the true poses, heard again with a quiet radio and with one whose ranges are
    half outliers or 1.5 m noisy: the headline (every beacon within 0.15 m) holds at the first and not
    at the second, and the report's text and figure say so."""
    from bimnav.experiments import uwb
    from bimnav.experiments.report import demo_model
    from bimnav.building import demo as layout

    monkeypatch.setattr(uwb, "UWB_SWEEP", {"uwb_noise_m": ("range noise σ (m)", (0.01, 1.5)),
                                           "uwb_outlier_p": ("outlier probability", (0.0, 0.6))})
    building = demo_model(tmp_path)
    trace: list = []
    uwb.survey_test_room(building, detections=4, localization="truth", trace=trace)
    truth = {b.id: b.position_m for b in layout.BEACONS}
    sweep = uwb.uwb_sensitivity(building, trace, truth, draws=1, detections=4)
    for name in ("uwb_noise_m", "uwb_outlier_p"):
        low, high = sweep[name]["points"]
        assert low["holds"] and low["beats_paper"] and set(low["per_beacon"]) == {"A1", "A3", "A4"}
        assert all(v["worst_m"] < 0.1 for v in low["per_beacon"].values())
        assert not high["holds"] and sweep[name]["stops_holding"] == high["value"]
    text = uwb._uwb_sweep_text(sweep)
    assert "every beacon within 0.15 m up to 0.01, not from 1.5" in text
    assert "every beacon within 0.15 m up to 0, not from 0.6" in text
    uwb._plot_uwb_sweep(sweep, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads(json.dumps(sweep, allow_nan=False)) == sweep  # plain JSON: no inf where nothing held


def test_a_negative_number_of_sweep_draws_is_one_line_and_exit_2(tmp_path, capsys):
    from bimnav.app.cli import main

    assert main(["experiment", "uwb", "--out", str(tmp_path / "report"), "--sweep-draws", "-1"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "--sweep-draws must be 0 or more" in line and not (tmp_path / "report").exists()
