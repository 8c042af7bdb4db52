"""Locating UWB beacons from a log and calibrating a tag's bias, on logs made here from known beacon
positions (the truth the answers are checked against), over several seeds."""

from __future__ import annotations

import numpy as np
import pytest

from bimnav.app.services.locate_assets import calibrate, locate_assets, record_assets
from bimnav.errors import BimnavError
from bimnav.navigation import Site
from small_buildings import two_rooms

BEACONS = {"b1": (2.0, 3.0, 1.0), "b2": (8.0, 4.0, 1.0), "b3": (5.0, 9.0, 1.0)}
TAG_Z = 0.3


def _write_log(path, seed: int, *, bias_m: float, noise_m: float = 0.03):
    """A tag driven twice round two circles at 0.5 m/s, ranging to every beacon at 10 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 160.0, 0.1)
    radius = np.where(t < 80, 3.0, 1.5)
    angle = t * 0.5 / radius
    tag = np.column_stack([5 + radius * np.cos(angle), 5 + radius * np.sin(angle), np.full_like(t, TAG_Z)])
    lines = ["t,anchor_id,range_m,tag_x,tag_y,tag_z"]
    for name, where in BEACONS.items():
        ranges = np.linalg.norm(tag - np.array(where), axis=1) + bias_m + rng.normal(0, noise_m, len(t))
        lines += [f"{ti:.2f},{name},{r:.4f},{x:.4f},{y:.4f},{z:.4f}" for ti, r, (x, y, z) in zip(t, ranges, tag)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_beacon_is_found_within_ten_centimetres_of_where_it_is(tmp_path, seed):
    log = _write_log(tmp_path / "r.csv", seed, bias_m=0.2)
    result = locate_assets(log, anchor_height=1.0, bias_m=0.2)
    found = {a["id"]: a for a in result["anchors"]}
    assert set(found) == set(BEACONS) and result["malformed_rows"] == 0 and result["rows"] == 3 * 1600
    for name, (x, y, z) in BEACONS.items():
        assert np.hypot(found[name]["x"] - x, found[name]["y"] - y) < 0.1, (name, found[name])
        assert found[name]["z"] == z and found[name]["detections"] >= 1


def test_a_beacon_without_a_known_height_is_counted_not_placed(tmp_path):
    log = _write_log(tmp_path / "r.csv", 0, bias_m=0.0)
    result = locate_assets(log, anchors_z={"b1": 1.0, "b2": 1.0})
    assert {a["id"] for a in result["anchors"]} == {"b1", "b2"}
    assert result["rejected_windows"]["anchor height unknown"] == 1


@pytest.mark.parametrize(("seed", "bias_m"), [(0, 0.25), (1, 0.1), (2, -0.05)])
def test_the_calibrated_bias_is_the_one_the_log_was_made_with(tmp_path, seed, bias_m):
    log = _write_log(tmp_path / "r.csv", seed, bias_m=bias_m)
    (tmp_path / "a.csv").write_text("anchor_id,x,y,z\n" + "".join(f"{k},{x},{y},{z}\n" for k, (x, y, z) in BEACONS.items()))
    result = calibrate(log, tmp_path / "a.csv", ["b1", "b3"])
    assert result["bias_m"] == pytest.approx(bias_m, abs=0.01)
    assert result["anchors"] == ["b1", "b3"] and result["samples"] == 2 * 1600
    with pytest.raises(BimnavError, match="no anchor 'b9'"):
        calibrate(log, tmp_path / "a.csv", ["b1", "b9"])


def test_located_assets_are_put_in_the_room_that_contains_them_and_into_the_site():
    building = two_rooms()
    site = Site(building)
    result = {"anchors": [
        {"id": "w", "x": 2.0, "y": 2.0, "z": 1.0, "std_x": 0.1, "std_y": 0.2, "detections": 3},
        {"id": "e", "x": 6.5, "y": 1.0, "z": 0.5, "std_x": 0.1, "std_y": 0.1, "detections": 5},
        {"id": "out", "x": 20.0, "y": 20.0, "z": 0.5, "std_x": 0.3, "std_y": 0.3, "detections": 1},
    ]}
    placed = {a["id"]: a for a in record_assets(result, building, site=site)}
    assert (placed["w"]["space"], placed["e"]["space"], placed["out"]["space"]) == ("W", "E", None)
    assert placed["w"]["room"] == building.space("W").label and placed["out"]["room"] is None
    stored = {a["id"]: a for a in site.assets()}
    assert set(stored) == {"w", "e", "out"} and stored["e"]["space"] == "E" and stored["e"]["x"] == 6.5
