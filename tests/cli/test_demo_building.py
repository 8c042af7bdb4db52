"""``bimnav demo-building``: the demo building written as IFC, and its as-built variant."""

from __future__ import annotations

from bimnav.ifc import load_building
from conftest import bimnav_cli as bimnav


def test_demo_building_writes_a_file_that_reads_back(tmp_path):
    out = bimnav("demo-building", tmp_path / "sub" / "demo.ifc")
    assert out.returncode == 0, out.stderr
    building = load_building(tmp_path / "sub" / "demo.ifc")
    assert {"CORRIDOR OUEST", "CORRIDOR EST"} <= {s.long_name for s in building.spaces}


def test_demo_building_refuses_a_name_that_is_not_ifc(tmp_path):
    out = bimnav("demo-building", tmp_path / "demo.txt")
    assert out.returncode == 2 and "must end in .ifc" in out.stderr and "Traceback" not in out.stderr


def test_the_as_built_variant_needs_a_file_of_its_own_ending_in_ifc(tmp_path):
    same = bimnav("demo-building", tmp_path / "demo.ifc", "--as-built", tmp_path / "demo.ifc")
    assert same.returncode == 2 and "needs a file of its own" in same.stderr and "Traceback" not in same.stderr
    wrong = bimnav("demo-building", tmp_path / "demo.ifc", "--as-built", tmp_path / "built.txt")
    assert wrong.returncode == 2 and "built.txt: the output file must end in .ifc" in wrong.stderr
    assert not (tmp_path / "demo.ifc").exists()  # refused before anything is written


def test_the_as_built_variant_lacks_the_partition_the_help_says_was_not_built(tmp_path):
    out = bimnav("demo-building", tmp_path / "demo.ifc", "--as-built", tmp_path / "built.ifc", "--upper-floor")
    assert out.returncode == 0, out.stderr
    assert out.stderr.splitlines() == [f"wrote {tmp_path / 'demo.ifc'}", f"wrote {tmp_path / 'built.ifc'} (as built)"]
    model, built = load_building(tmp_path / "demo.ifc"), load_building(tmp_path / "built.ifc")
    assert "W-B202-B203" in {w.name for w in model.walls} and "W-B202-B203" not in {w.name for w in built.walls}
    assert len(model.storeys) == len(built.storeys) == 2  # --upper-floor: R+1 on both
    assert {s.id for s in model.spaces} == {s.id for s in built.spaces}  # the same GlobalIds for what both have


def test_the_as_built_series_writes_its_runs_and_truth(tmp_path):
    import json

    out = bimnav("demo-building", tmp_path / "demo.ifc", "--as-built-series", tmp_path / "series", "--runs", "3",
                 "--seed", "4")
    assert out.returncode == 0, out.stderr
    truth = json.loads((tmp_path / "series" / "truth.json").read_text())
    assert (truth["seed"], truth["runs"], truth["files"]) == (4, 3, ["run-01.ifc", "run-02.ifc", "run-03.ifc"])
    assert [(p["since"], p["until"]) for p in truth["changes"]] == [(1, 2), (2, 3)]
    assert all((tmp_path / "series" / name).is_file() for name in truth["files"])
    same = bimnav("demo-building", tmp_path / "demo.ifc", "--as-built-series", tmp_path / "same", "--runs", "2",
                  "--unchanged")
    assert same.returncode == 0, same.stderr
    assert json.loads((tmp_path / "same" / "truth.json").read_text())["changes"] == [{"since": 1, "until": 2,
                                                                                       "changes": []}]


def test_the_series_options_are_refused_in_one_line_where_they_make_no_sense(tmp_path):
    (tmp_path / "file").write_text("")
    for extra, message in ((["--unchanged"], "give it"),
                           (["--as-built-series", tmp_path / "s", "--runs", "1"], "at least 2 runs"),
                           (["--as-built-series", tmp_path / "file"], "not a folder"),
                           (["--as-built-series", tmp_path / "s", "--upper-floor"], "leave out --upper-floor")):
        out = bimnav("demo-building", tmp_path / "demo.ifc", *extra)
        assert out.returncode == 2, extra
        assert len(out.stderr.strip().splitlines()) == 1 and message in out.stderr, out.stderr
    assert not (tmp_path / "demo.ifc").exists()  # refused before anything is written
