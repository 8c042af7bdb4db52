"""The paper's numbers in one data file (experiments/paper.toml): it is shipped, every section reads,
each figure's words carry its value, and the experiments take their targets from it."""

from __future__ import annotations

import re
import tomllib

import pytest

from bimnav.experiments import paper
from conftest import ROOT


def test_every_section_reads_and_a_caller_s_change_reaches_no_other():
    for name in paper.SECTIONS:
        assert paper.section(name)
    first = paper.section("uwb")
    first["table_1"]["mean_error_x_m"] = 1.0
    first["loop"].append([0.0, 0.0])
    assert paper.section("uwb")["table_1"]["mean_error_x_m"] == 0.119 and len(paper.section("uwb")["loop"]) == 4
    with pytest.raises(KeyError, match="no section 'fig13'"):
        paper.section("fig13")


def test_the_file_is_package_data_of_the_wheel():
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "paper.toml" in package_data["bimnav.experiments"]
    assert (ROOT / "src" / "bimnav" / "experiments" / "paper.toml").is_file()


def _numbers(text: str) -> set[float]:
    return {float(n.replace("−", "-")) for n in re.findall(r"[−-]?\d+(?:\.\d+)?", text)}


def test_each_figure_s_words_carry_its_value_and_the_paper_s_text_says_it():
    """The oracle: the numbers as the paper's prose in the same file gives them."""
    study = paper.section("study")
    for key in ("clicks_per_minute_ratio", "completion_difference_s", "area_difference_m2", "basic_crossing_share"):
        value, shown = study[key]["value"], study[key]["shown"]
        scale = 100 if shown.endswith("%") else 1  # a share shown as a percentage
        assert value * scale in _numbers(shown), key
        assert abs(value) * scale in _numbers(study["text"]), key  # the prose says "47 s longer", unsigned
    uwb = paper.section("uwb")
    assert set(uwb["table_1"].values()) <= _numbers(uwb["text"])
    assert str(uwb["detections"]) in uwb["text"]


def test_the_experiments_set_their_results_beside_the_file_s_numbers():
    from bimnav.experiments import glass, hazard, missions, study_report, uwb, uwb_room, uwb_sweep

    assert uwb_room.PAPER_TABLE_1 == {"mean_error_x_m": 0.119, "mean_error_y_m": 0.115}
    assert uwb_sweep.WITHIN_M == paper.section("uwb")["within_m"]
    for module, name in ((uwb, "uwb"), (glass, "glass"), (hazard, "hazard"), (missions, "missions"),
                         (study_report, "study")):
        assert module.PAPER == paper.section(name)["text"]
    rows = uwb._headline({"seeds": [0], "x": {"n": 1, "missed": 0, "mean": 0.1, "low": 0.1, "high": 0.1, "worst": 0.1,
                                              "worst_is": "max"},
                          "y": {"n": 1, "missed": 0, "mean": 0.1, "low": 0.1, "high": 0.1, "worst": 0.1,
                                "worst_is": "max"}})
    assert [r["paper"] for r in rows] == ["0.119 m", "0.115 m"]
    assert [r["agrees"].split(":")[0] for r in rows] == ["yes", "yes"]  # 0.1 beats x's 0.119 and y's 0.115
