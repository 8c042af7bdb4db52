"""``bimnav study analyze``: a study log's tables, and logs that are not one."""

from __future__ import annotations

from conftest import bimnav_cli as bimnav


def test_study_analyze_refuses_a_file_that_is_not_a_study_log(tmp_path):
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    out = bimnav("study", "analyze", tmp_path / "x.csv")
    assert out.returncode == 2 and "not a bimnav study log" in out.stderr and "Traceback" not in out.stderr
    (tmp_path / "y.csv").write_text("participant,mode,t_s,kind,name,value\nP1,basic,abc,click,map,1\n")
    out = bimnav("study", "analyze", tmp_path / "y.csv")
    assert out.returncode == 2 and "line 2: t_s is not a number: 'abc'" in out.stderr


def test_study_needs_its_subcommand_and_an_existing_log(tmp_path):
    bare = bimnav("study")
    assert bare.returncode == 2 and "STUDY_COMMAND" in bare.stderr
    missing = bimnav("study", "analyze", tmp_path / "none.csv")
    assert missing.returncode == 2 and "Traceback" not in missing.stderr
