"""The radio model's sensitivity sweep: it hears a recorded drive as the simulator's radio does, and
finds where the test-room headline stops holding."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # test-room drives in the twin


def test_the_sweep_hears_a_drive_again_as_the_simulator_s_radio_hears_it(tmp_path):
    """The sensitivity sweep re-hears a recorded drive many readings at once (uwb_sweep.radio_ranges,
    bimnav.sim.radio's vectorised draws): on the model's own numbers it must hear what the simulator
    does, one reading at a time. The robot stands where A3's line of sight is blocked by the high box and the others' are not;
    per beacon the share heard and the range's excess over the true distance agree."""
    from bimnav.experiments.report import demo_model
    from bimnav.experiments.uwb_room import radio_geometry
    from bimnav.experiments.uwb_sweep import radio_ranges
    from bimnav.geometry import Pose2D
    from bimnav.grid import build_occupancy_grid
    from bimnav.sim import Simulator, demo_world
    from bimnav.sim.simulator import SensorSpec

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
    from bimnav.building import demo as layout
    from bimnav.experiments import uwb_room, uwb_sweep
    from bimnav.experiments.report import demo_model

    monkeypatch.setattr(uwb_sweep, "UWB_SWEEP", {"uwb_noise_m": ("range noise σ (m)", (0.01, 1.5)),
                                                 "uwb_outlier_p": ("outlier probability", (0.0, 0.6))})
    building = demo_model(tmp_path)
    trace: list = []
    uwb_room.survey_test_room(building, detections=4, localization="truth", trace=trace)
    truth = {b.id: b.position_m for b in layout.BEACONS}
    sweep = uwb_sweep.uwb_sensitivity(building, trace, truth, draws=1, detections=4)
    for name in ("uwb_noise_m", "uwb_outlier_p"):
        low, high = sweep[name]["points"]
        assert low["holds"] and low["beats_paper"] and set(low["per_beacon"]) == {"A1", "A3", "A4"}
        assert all(v["worst_m"] < 0.1 for v in low["per_beacon"].values())
        assert not high["holds"] and sweep[name]["stops_holding"] == high["value"]
    text = uwb_sweep.sweep_section(sweep)
    assert "every beacon within 0.15 m up to 0.01, not from 1.5" in text
    assert "every beacon within 0.15 m up to 0, not from 0.6" in text
    uwb_sweep.plot_uwb_sweep(sweep, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads(json.dumps(sweep, allow_nan=False)) == sweep  # plain JSON: no inf where nothing held
