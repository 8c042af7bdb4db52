"""``bimnav bcf``: what it refuses before writing anything (the file itself: tests/app/exports/test_bcf.py)."""

from __future__ import annotations

from bimnav.navigation.site_store import SiteStore
from conftest import bimnav_cli


def test_bcf_refuses_a_missing_state_or_a_name_that_is_not_bcf(demo_ifc, tmp_path):
    missing = bimnav_cli("bcf", demo_ifc, "--state", tmp_path / "none.db", "-o", tmp_path / "f.bcf")
    assert missing.returncode == 2 and "no such site state" in missing.stderr and "Traceback" not in missing.stderr
    SiteStore(tmp_path / "site.db").close()
    wrong = bimnav_cli("bcf", demo_ifc, "--state", tmp_path / "site.db", "-o", tmp_path / "f.zip")
    assert wrong.returncode == 2 and "must end in .bcf" in wrong.stderr


def test_bcf_never_writes_the_findings_over_the_model_itself(demo_ifc, tmp_path):
    (tmp_path / "model.ifc").symlink_to(demo_ifc)
    SiteStore(tmp_path / "site.db").close()
    before = demo_ifc.read_bytes()
    out = bimnav_cli("bcf", tmp_path / "model.ifc", "--state", tmp_path / "site.db", "-o", tmp_path / "f.bcf",
                     "--write-ifc", demo_ifc)
    assert out.returncode == 2 and "write the findings into a copy" in out.stderr and "Traceback" not in out.stderr
    assert demo_ifc.read_bytes() == before and not (tmp_path / "f.bcf").exists()


def test_bcf_needs_its_state_and_output(demo_ifc):
    out = bimnav_cli("bcf", demo_ifc)
    assert out.returncode == 2 and "--state" in out.stderr and "-o/--out" in out.stderr
