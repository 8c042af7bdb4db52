"""``bimnav report``: what it refuses before writing (the page itself: tests/app/exports/test_survey_report.py)."""

from __future__ import annotations

from bimnav.navigation.site_store import SiteStore
from conftest import bimnav_cli


def test_report_refuses_a_missing_state_and_an_output_that_is_a_file(demo_ifc, tmp_path):
    missing = bimnav_cli("report", demo_ifc, "--state", tmp_path / "none.db", "-o", tmp_path / "r")
    assert missing.returncode == 2 and "no such site state" in missing.stderr and "Traceback" not in missing.stderr
    SiteStore(tmp_path / "site.db").close()
    (tmp_path / "file").write_text("x")
    wrong = bimnav_cli("report", demo_ifc, "--state", tmp_path / "site.db", "-o", tmp_path / "file")
    assert wrong.returncode == 2 and "not a folder" in wrong.stderr and "Traceback" not in wrong.stderr


def test_report_needs_its_state_and_output(demo_ifc):
    out = bimnav_cli("report", demo_ifc, "-o", "somewhere")
    assert out.returncode == 2 and "--state" in out.stderr and "Traceback" not in out.stderr
