"""``bimnav experiment``: what it refuses before running one (the experiments themselves:
tests/app/test_experiments.py and beside it)."""

from __future__ import annotations

import pytest

from conftest import bimnav_cli as bimnav


@pytest.mark.parametrize(("args", "message"), [
    (["hazard", "--office-a", "{tmp}/none.ifc"], "none.ifc: no such file"),
    (["uwb", "--sweep-draws", "-1"], "--sweep-draws must be 0 or more, got -1"),
    (["glass", "--seeds", "0"], "argument --seeds: '0' is not a positive number"),
    (["missions", "--pairs", "two"], "argument --pairs: 'two' is not a whole number"),
    (["tables"], "invalid choice: 'tables'"),
])
def test_a_bad_experiment_option_is_refused_before_any_work(tmp_path, args, message):
    out = bimnav("experiment", *[a.format(tmp=tmp_path) for a in args], "--out", tmp_path / "report")
    assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "report").exists()
