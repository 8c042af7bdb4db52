"""``bimnav uwb-calibrate``: a tag's range bias from beacons at known positions, on a real log."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from conftest import SHARED, bimnav_cli

RCV = SHARED / "uwb" / "rcv_uwb"


def _mean_excess_m(anchors: list[str]) -> float:
    """Mean of measured range minus true distance over every valid row to ``anchors``: the bias an
    unweighted fit of a constant would find."""
    truth = {}
    with (RCV / "anchors.csv").open() as stream:
        for row in csv.DictReader(stream):
            truth[row["anchor_id"]] = np.array([float(row["x"]), float(row["y"]), float(row["z"])])
    excess = []
    with (RCV / "ranges.csv").open() as stream:
        for row in csv.DictReader(stream):
            if row["anchor_id"] in anchors and float(row["range_m"]) >= 0:
                tag = np.array([float(row["tag_x"]), float(row["tag_y"]), float(row["tag_z"])])
                excess.append(float(row["range_m"]) - np.linalg.norm(tag - truth[row["anchor_id"]]))
    return float(np.mean(excess))


@pytest.mark.parametrize("anchors", [["s1_a1"], ["s1_a2"], ["s1_a1", "s1_a2"]])
def test_the_bias_is_the_ranges_excess_over_the_true_distances(anchors):
    argv = ["uwb-calibrate", RCV / "ranges.csv", "--anchors", RCV / "anchors.csv", "--json"]
    out = bimnav_cli(*argv, *[a for anchor in anchors for a in ("--use", anchor)])
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["anchors"] == anchors and result["samples"] > 100
    assert result["bias_m"] == pytest.approx(_mean_excess_m(anchors), abs=0.05)


def test_the_text_answer_names_the_bias_the_samples_and_the_anchors():
    argv = ["uwb-calibrate", RCV / "ranges.csv", "--anchors", RCV / "anchors.csv", "--use", "s1_a1"]
    result = json.loads(bimnav_cli(*argv, "--json").stdout)
    text = bimnav_cli(*argv)
    assert text.stdout == f"bias {result['bias_m']:+.3f} m from {result['samples']} ranges to s1_a1\n"


def test_unknown_beacons_and_missing_options_are_refused_in_one_line(tmp_path):
    out = bimnav_cli("uwb-calibrate", RCV / "ranges.csv", "--anchors", RCV / "anchors.csv", "--use", "zz")
    assert out.returncode == 2 and "no anchor 'zz'" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    (tmp_path / "anchors.csv").write_text("anchor_id,x,y,z\nfar,100,100,1\n")
    none = bimnav_cli("uwb-calibrate", RCV / "ranges.csv", "--anchors", tmp_path / "anchors.csv", "--use", "far")
    assert none.returncode == 2 and "no ranges to far" in none.stderr
    bare = bimnav_cli("uwb-calibrate", RCV / "ranges.csv", "--use", "s1_a1")
    assert bare.returncode == 2 and "--anchors" in bare.stderr
