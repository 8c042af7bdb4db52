"""``bimnav demo-building --schedule`` and ``--build-series DIR --weeks N``: the demo with its 4-D schedule,
and the site week by week; a bad count of weeks is one line, before anything is written."""

from __future__ import annotations

import json

from conftest import bimnav_cli as bimnav


def test_the_scheduled_demo_lists_its_tasks_in_inspect(tmp_path):
    out = bimnav("demo-building", tmp_path / "design.ifc", "--schedule")
    assert out.returncode == 0, out.stderr
    schedule = json.loads(bimnav("inspect", tmp_path / "design.ifc", "--json").stdout)["schedule"]
    assert len(schedule["tasks"]) == 12
    assert [t["identification"] for t in schedule["tasks"] if t["parent"] is None] == ["GO", "FA", "CL", "ME"]


def test_the_build_series_writes_its_weeks_and_their_truth(tmp_path):
    out = bimnav("demo-building", tmp_path / "design.ifc", "--build-series", tmp_path / "weeks", "--weeks", "2")
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in (tmp_path / "weeks").iterdir()) == ["truth.json", "week-01.ifc", "week-02.ifc"]
    truth = json.loads((tmp_path / "weeks" / "truth.json").read_text(encoding="utf-8"))
    assert [w["week"] for w in truth["weeks"]] == [1, 2]
    assert json.loads(bimnav("inspect", tmp_path / "design.ifc", "--json").stdout)["schedule"] is not None


def test_a_bad_count_of_weeks_is_one_line_and_nothing_is_written(tmp_path):
    for args, message in ((("--build-series", tmp_path / "w", "--weeks", "0"), "--weeks 0: give 1 to 52 weeks"),
                          (("--weeks", "3"), "give --build-series DIR")):
        out = bimnav("demo-building", tmp_path / "design.ifc", *args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "design.ifc").exists() and not (tmp_path / "w").exists()
