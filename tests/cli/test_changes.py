"""``bimnav changes``: two runs of a site state compared, as JSON and a page; bad input in one line."""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
import zipfile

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


def test_the_bcf_beside_the_page_keeps_the_topic_of_a_finding_seen_again(demo_with_runs, tmp_path, capsys):
    """Runs 1 → 2 and, after a third run that no longer sees the wall, 2 → 3: one topic, one GUID, Closed
    with a third comment; read back with xml.etree."""
    pytest.importorskip("bcf.v3.bcfxml")
    path, state = demo_with_runs
    assert main(["changes", str(path), "--state", str(state), "-o", str(tmp_path / "a"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["bcf"] == str(tmp_path / "a" / "changes.bcf")
    store = SiteStore(state)
    store.record_survey_run(40.0, 50.0, {"rooms": [], "deviations": []})
    store.close()
    assert main(["changes", str(path), "--state", str(state), "-o", str(tmp_path / "b")]) == 0
    assert "wrote 1 topic(s) into" in capsys.readouterr().out
    (first,), (second,) = (_topics(tmp_path / name / "changes.bcf") for name in ("a", "b"))
    assert first[0] == second[0] and (first[1], second[1]) == ("Open", "Closed")
    assert [date for date, _ in second[2]] == ["1970-01-01T00:00:30Z", "1970-01-01T00:00:50Z"]
    assert second[2][-1][1] == "No longer seen in survey run 3: closed." and first[2] == second[2][:1]


def test_without_bcf_client_the_page_is_written_and_a_warning_names_the_extra(demo_with_runs, tmp_path, capsys,
                                                                               monkeypatch):
    for name in [n for n in sys.modules if n == "bcf" or n.startswith("bcf.")] + ["bcf"]:
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError, as for a package not installed
    path, state = demo_with_runs
    assert main(["changes", str(path), "--state", str(state), "-o", str(tmp_path / "out"), "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["bcf"] is None and (tmp_path / "out" / "index.html").is_file()
    assert not (tmp_path / "out" / "changes.bcf").exists()
    assert "changes.bcf not written" in out.err and "bimnav[bcf]" in out.err


def _topics(path) -> list[tuple[str, str, list[tuple[str, str]]]]:
    with zipfile.ZipFile(path) as bcf:
        topics = [ET.fromstring(bcf.read(n)).find("Topic") for n in bcf.namelist() if n.endswith("markup.bcf")]
    return [(t.get("Guid"), t.get("TopicStatus"), [(c.findtext("Date"), c.findtext("Comment"))
                                                  for c in t.findall("Comments/Comment")]) for t in topics]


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
