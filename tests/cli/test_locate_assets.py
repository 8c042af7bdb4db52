"""`bimnav locate-assets` on real logs, on broken ones and into the site state and the model."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import SHARED, bimnav_cli

RCV = SHARED / "uwb" / "rcv_uwb"


bimnav = bimnav_cli


def test_locate_assets_json_on_a_real_log():
    calibration = json.loads(bimnav("uwb-calibrate", RCV / "ranges.csv", "--anchors", RCV / "anchors.csv",
                                    "--use", "s1_a1", "--use", "s1_a2", "--json").stdout)
    assert 0.1 < calibration["bias_m"] < 0.35  # the README: +0.16 … +0.35 m per anchor
    out = bimnav("locate-assets", RCV / "ranges.csv", "--anchors-z", RCV / "anchors.csv",
                 "--bias", calibration["bias_m"], "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    truth = {}
    for line in (RCV / "anchors.csv").read_text().splitlines()[1:]:
        name, x, y, z = line.split(",")
        truth[name] = (float(x), float(y))
    found = {a["id"]: a for a in report["anchors"]}
    assert {"s1_a3", "s1_a4", "s6_a1"} <= set(found)
    for anchor in ("s1_a3", "s1_a4"):  # not used for the calibration
        a = found[anchor]
        assert set(a) == {"id", "x", "y", "z", "detections", "std_x", "std_y", "quality", "residual_rms_m",
                          "covariance", "gated", "windows_used", "windows_rejected", "ranges_used", "ranges_gated",
                          "ranges_downweighted", "noise_m", "mirror_ambiguity", "bias_m", "bias_std_m"}
        assert a["quality"] == "windows" and a["residual_rms_m"] < 0.3 and len(a["covariance"]) == 2
        assert np.hypot(a["x"] - truth[anchor][0], a["y"] - truth[anchor][1]) < 0.25
    assert report["rejected_windows"]["straight-line trajectory"] > 0
    # what was gated, and why, per anchor: s1_a4's five range spikes; sequence 5's refused windows
    assert found["s1_a4"]["ranges_gated"] == {"range spike": 5} and found["s1_a4"]["gated"]["range spike"] == 5
    line = found["s5_a2"]
    assert line["quality"] == "whole log" and line["windows_used"] == 0
    assert line["windows_rejected"]["straight-line trajectory"] > 0 and line["ranges_used"] > 1000
    # every anchor of the log is placed, the hover and the line flight included
    assert len(found) == 24


def test_malformed_rows_are_counted_not_fatal(tmp_path):
    lines = (RCV / "ranges.csv").read_text().splitlines()
    broken = lines[:1] + lines[1:3000] + [
        "1.0,s1_a1,-3.0,0,0,0,sequence1,0",  # negative range
        "1.0,s1_a1,nan,0,0,0,sequence1,0",  # NaN
        "1.0,s1_a1,abc,0,0,0,sequence1,0",  # not a number
        "1.0,s1_a1",  # missing columns
    ]
    path = tmp_path / "ranges.csv"
    path.write_text("\n".join(broken) + "\n")
    out = bimnav("locate-assets", path, "--anchor-height", 0.57, "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["malformed_rows"] == 4


def test_unusable_inputs_get_one_line_and_status_2(tmp_path):
    (tmp_path / "wrong.csv").write_text("time,range\n1,2\n")
    cases = [
        (["locate-assets", tmp_path / "wrong.csv", "--anchor-height", "1"], "missing column(s) t, anchor_id"),
        (["locate-assets", tmp_path / "none.csv", "--anchor-height", "1"], "no such file"),
    ]
    for args, message in cases:
        out = bimnav(*args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out.stderr
    out = bimnav("locate-assets", RCV / "ranges.csv")  # neither height option
    assert out.returncode == 2 and "Traceback" not in out.stderr


@pytest.mark.slow  # simulates the laps that record the log
def test_located_assets_go_into_the_site_state_and_a_copy_of_the_model(tmp_path, demo_ifc):
    """A log recorded in the demo building (written here from the simulator's radio) → assets with rooms."""
    from bimnav.experiments.uwb_room import loop_path
    from bimnav.geometry import Pose2D
    from bimnav.grid import build_occupancy_grid
    from bimnav.ifc import load_building
    from bimnav.navigation import ControllerConfig, PurePursuit, SiteStore
    from bimnav.sim import Simulator, demo_world

    building = load_building(demo_ifc)
    world = demo_world(building, build_occupancy_grid(building), walker=False)
    sim = Simulator(world, Pose2D(5.8, 4.6, 0.0), seed=4)
    controller = PurePursuit(loop_path(4), ControllerConfig(max_speed_mps=0.5))
    lines = ["t,anchor_id,range_m,tag_x,tag_y,tag_z"]
    while controller.remaining_m > 0.3:
        sim.send_velocity(*controller.command(sim.true_pose()))
        sim.advance(0.05)
        lines += [f"{r.time_s:.3f},{r.beacon_id},{r.range_m:.4f},{r.tag_x_m:.4f},{r.tag_y_m:.4f},{r.tag_z_m:.4f}"
                  for r in sim.uwb_ranges()]
    (tmp_path / "ranges.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "z.csv").write_text("anchor_id,z\n" + "".join(f"{b.id},{b.position_m[2]}\n" for b in world.beacons))
    out = bimnav("locate-assets", tmp_path / "ranges.csv", "--anchors-z", tmp_path / "z.csv", "--bias", "0.2",
                 "--ifc", demo_ifc, "--write-ifc", tmp_path / "with.ifc", "--state", tmp_path / "site.db", "--json")
    assert out.returncode == 0, out.stderr
    found = {a["id"]: a for a in json.loads(out.stdout)["anchors"]}
    assert len(found) >= 3 and all(a["room"] == "SALLE D'ESSAI" for a in found.values())
    stored = {a["id"]: a for a in SiteStore(tmp_path / "site.db").assets()}
    assert set(stored) == set(found)
    assert {a.id for a in load_building(tmp_path / "with.ifc").assets} == set(found)
    refused = bimnav("locate-assets", tmp_path / "ranges.csv", "--anchor-height", "1", "--state", tmp_path / "s.db")
    assert refused.returncode == 2 and "give --ifc" in refused.stderr
