"""``bimnav changes``: two runs of a site state compared, as JSON and a page; bad input in one line."""

from __future__ import annotations

import json

import pytest

from bimnav.cli import main
from bimnav.ifc.demo import write_demo_building
from bimnav.navigation.deviation_record import WALL_NOT_BUILT, Deviation
from bimnav.navigation.site_store import SiteStore


@pytest.fixture()
def demo_with_runs(tmp_path):
    path = write_demo_building(tmp_path / "demo.ifc")
    state = tmp_path / "site.db"
    store = SiteStore(state)
    wall = Deviation("wall_not_built:W", WALL_NOT_BUILT, None, "W", ("W",), "POLYGON ((10 5, 10.2 5, 10.2 9, 10 9, 10 5))",
                     10.1, 7.0, 0.9, {"scans": 12}, 12.0, 18.0, "").to_dict()  # as a survey's record keeps it
    store.record_survey_run(0.0, 10.0, {"rooms": [], "deviations": []})
    store.record_survey_run(20.0, 30.0, {"rooms": [], "deviations": [wall]})
    store.close()
    return path, state


def test_the_last_two_runs_compared_as_json_and_a_page(demo_with_runs, tmp_path, capsys):
    path, state = demo_with_runs
    assert main(["changes", str(path), "--state", str(state), "-o", str(tmp_path / "out"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert (result["since"], result["until"]) == (1, 2)
    assert [(c["kind"], c["status"], c["element"]) for c in result["changes"]] == [("wall_not_built", "new", "W")]
    assert set(result["changes"][0]) == {"kind", "status", "element", "footprint_wkt", "asset", "room", "evidence"}
    assert (tmp_path / "out" / "index.html").is_file()


@pytest.mark.parametrize(("extra", "message"), [(["--since", "5"], "no survey run 5"),
                                                (["--since", "2", "--until", "1"], "not before")])
def test_a_bad_run_is_named_in_one_line(demo_with_runs, tmp_path, capsys, extra, message):
    path, state = demo_with_runs
    assert main(["changes", str(path), "--state", str(state), "-o", str(tmp_path / "out"), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_state_without_two_runs_says_so(tmp_path, capsys):
    path = write_demo_building(tmp_path / "demo.ifc")
    SiteStore(tmp_path / "site.db").close()
    assert main(["changes", str(path), "--state", str(tmp_path / "site.db"), "-o", str(tmp_path / "out")]) == 2
    assert "two survey runs; the site state has 0" in capsys.readouterr().err
    assert main(["changes", str(path), "--state", str(tmp_path / "none.db"), "-o", str(tmp_path / "out")]) == 2
    assert "no such site state file" in capsys.readouterr().err
