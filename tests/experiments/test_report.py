"""How the report gives a figure: N, a bootstrap 95 % interval of the mean, the worst case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bimnav.experiments.report import headline, show, spread


def test_spread_gives_n_the_mean_a_bootstrap_interval_and_the_worst_case():
    rng = np.random.default_rng(3)
    data = rng.normal(10.0, 2.0, 400)
    s = spread(data, resamples=4000)
    # the oracle: for a large sample the bootstrap interval of the mean is the normal one, mean ± 1.96 sd/√n
    half = 1.96 * data.std(ddof=1) / math.sqrt(len(data))
    assert s["n"] == 400 and s["mean"] == pytest.approx(data.mean())
    assert s["low"] == pytest.approx(data.mean() - half, abs=0.15 * half)
    assert s["high"] == pytest.approx(data.mean() + half, abs=0.15 * half)
    assert s["worst"] == data.max() and spread(data, worst="min")["worst"] == data.min()
    assert spread(data) == spread(data)  # seeded: the same interval each time
    one = spread([4.0])
    assert (one["n"], one["low"], one["high"], one["worst"]) == (1, 4.0, 4.0, 4.0)
    assert spread([])["n"] == 0 and show(spread([])) == "– (N = 0)"
    assert show(spread([1.0, 1.0, 1.0]), 1, " s") == "1.0 s [1.0, 1.0], worst 1.0 s (N = 3)"
    with pytest.raises(ValueError):
        spread([1.0], worst="median")


def test_a_section_is_its_markdown_then_the_paper_and_its_summary_as_json(tmp_path):
    import json

    from bimnav.experiments.report import write_section

    summary = {"headline": [headline("Fig. 1", "0.1 m", "0.05 m", "yes")], "value": 0.25}
    assert write_section(tmp_path / "s", "fig1", "## Fig. 1\n\nours.\n\n\n", summary, paper="  the paper's.  ") is summary
    assert (tmp_path / "s" / "fig1.md").read_text() == "## Fig. 1\n\nours.\n\n**The paper, beside ours.** the paper's.\n"
    assert json.loads((tmp_path / "s" / "summary.json").read_text()) == summary
    assert summary["headline"][0] == {"figure": "Fig. 1", "paper": "0.1 m", "bimnav": "0.05 m", "agrees": "yes"}


def test_a_shared_model_is_found_where_bimnav_shared_points_and_none_where_it_is_not(tmp_path, monkeypatch):
    from bimnav.experiments.report import find_model

    (tmp_path / "ifc").mkdir()
    (tmp_path / "ifc" / "x.ifc").write_text("ISO-10303-21;")
    monkeypatch.setenv("BIMNAV_SHARED", str(tmp_path))
    assert find_model("x.ifc") == tmp_path / "ifc" / "x.ifc"
    monkeypatch.chdir(tmp_path)  # nor beside the working folder
    assert find_model("absent.ifc") is None


def test_a_sweep_figure_is_drawn_with_a_panel_each(tmp_path):
    from bimnav.experiments.report import plot_sweep

    panels = [{"label": "a", "x": [0, 1, 2], "default": 1, "series": [{"label": "s", "y": [1, 2, 3], "low": [0, 1, 2],
                                                                       "high": [2, 3, 4]}]},
              {"label": "b", "x": [0, 1], "title": "b", "series": [{"label": "t", "y": [3, 1], "style": "s-"}]}]
    plot_sweep(panels, tmp_path / "sweep.png", ylabel="m", title="two", hlines=[(1.5, "limit", {"color": "r"})])
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
