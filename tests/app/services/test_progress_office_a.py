"""Progress on a real model: Office_A (IFC2X3, no schedule of its own) with a schedule this test writes
beside a copy (``office.schedule.csv``: per storey, its envelope and its partitions by zone, the quarters of
the storey's walls), its site a copy with half of Level 1's south-east partitions not yet built. A survey
of Level 1 in the twin gives every judged wall it saw the state the site's file has; Level 2, not driven,
is not observed; the south-east zone is behind, the others not."""

from __future__ import annotations

import shutil
from datetime import datetime

import ifcopenshell
import pytest

from bimnav.app.services.progress import progress
from bimnav.app.services.survey import SurveyRequest, run_survey
from bimnav.ifc import load_building
from bimnav.ifc.demo_schedule import remove_elements
from bimnav.navigation import SiteStore
from conftest import shared_ifc

ZONES = ("nord-ouest", "nord-est", "sud-ouest", "sud-est")


def _zones(building, storey: str) -> tuple[list[str], dict[str, list[str]]]:
    """The storey's opaque walls: those within 1 m of the extent of their centres (the envelope), and the
    others by the quarter of that extent they stand in."""
    walls = [w for w in building.walls if w.storey == storey and not w.is_glass]
    centres = {w.id: w.footprint.centroid for w in walls}
    xs, ys = [c.x for c in centres.values()], [c.y for c in centres.values()]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    envelope = [w.id for w in walls if min(abs(centres[w.id].x - x0), abs(centres[w.id].x - x1),
                                            abs(centres[w.id].y - y0), abs(centres[w.id].y - y1)) < 1.0]
    zones: dict[str, list[str]] = {z: [] for z in ZONES}
    for w in walls:
        if w.id not in envelope:
            c = centres[w.id]
            zones[("nord" if c.y >= (y0 + y1) / 2 else "sud") + "-" + ("est" if c.x >= (x0 + x1) / 2 else "ouest")].append(w.id)
    return envelope, zones


@pytest.mark.slow  # a survey of Office_A's Level 1
def test_a_survey_of_office_a_judges_its_walls_as_the_site_has_them(tmp_path):
    design = tmp_path / "office.ifc"
    shutil.copy(shared_ifc("Office_A_20110811.ifc"), design)
    plain = load_building(design)
    rows, late = ["id,task,parent,start,finish,elements"], []
    for n, storey in enumerate(s for s in plain.storeys if s.name in ("Level 1", "Level 2")):
        envelope, zones = _zones(plain, storey.id)
        week = 7 * n
        rows += [f"N{n + 1},{storey.name},,,,",
                 f"N{n + 1}.E,{storey.name} – enveloppe,N{n + 1},2026-03-{2 + week:02d},2026-03-{6 + week:02d},"
                 + " ".join(envelope)]
        rows += [f"N{n + 1}.{k},{storey.name} – cloisons {zone},N{n + 1},2026-03-{9 + week:02d},"
                 f"2026-03-{13 + week:02d}," + " ".join(zones[zone]) for k, zone in enumerate(ZONES, start=1)]
        late += zones["sud-est"][:len(zones["sud-est"]) // 2] if n == 0 else []
    (tmp_path / "office.schedule.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    model = ifcopenshell.open(str(design))
    remove_elements(model, late)
    model.write(str(tmp_path / "site.ifc"))
    building, site = load_building(design), load_building(tmp_path / "site.ifc")
    assert building.schedule is not None and building.schedule.source == "csv"
    result = run_survey(building, SurveyRequest(storey="Level 1", seed=0, world=site, state=tmp_path / "site.db"))
    assert result.outcome == "SUCCEEDED" and result.collisions == 0
    store = SiteStore(tmp_path / "site.db")
    runs = store.survey_runs()
    store.close()
    report = progress(building, runs[-1], datetime(2026, 3, 13, 17), runs)
    standing = {w.id for w in site.walls}
    verdicts = [(e["state"], "built" if e["id"] in standing else "not_built") for e in report["elements"]
                if e["state"] in ("built", "not_built")]
    wrong = [v for v in verdicts if v[0] != v[1]]
    assert not wrong, wrong
    said_missing = sum(s == "not_built" for s, _ in verdicts)
    assert said_missing >= 0.75 * len(late)  # most of what is not built seen so; none said so wrongly
    level_1 = [e for e in report["elements"] if building.schedule.producer[e["id"]].startswith("N1")]
    assert sum(e["state"] == "built" for e in level_1) >= 0.6 * len(level_1)
    tasks = {t["id"]: t for t in report["tasks"]}
    assert all(tasks[f"N2.{k}"]["not_observed"] == tasks[f"N2.{k}"]["elements"] for k in range(1, 5))
    assert {t for t, row in tasks.items() if row["behind"]} == {"N1", "N1.4"}
