"""Office_A given a schedule by storey and zone (bimnav.experiments.progress_office), checked without a
survey (the survey is the experiment's, docs/progress.md): the schedule written beside the copy is what the
copy reads, its envelope and zone tasks share out each storey's opaque walls, each wall once; the site's
file lacks exactly the late walls, with the doors in them."""

from __future__ import annotations

import ifcopenshell
import pytest

from bimnav.experiments.progress_office import STOREYS, ZONES, write_office_case
from bimnav.ifc import load_building
from conftest import shared_ifc


@pytest.mark.slow  # Office_A read, copied and written
def test_office_a_gets_tasks_by_storey_and_zone_and_a_site_without_the_late_walls(load_real, tmp_path):
    design, site, late = write_office_case(shared_ifc("Office_A_20110811.ifc"), tmp_path)
    office = load_real("Office_A_20110811.ifc")
    schedule = load_building(design).schedule
    assert schedule is not None and schedule.source == "csv"
    names = [t.name for t in schedule.tasks]
    assert names[:6] == ["Level 1", "Level 1 – enveloppe", *(f"Level 1 – cloisons {z}" for z in ZONES)]
    for storey in (s for s in office.storeys if s.name in STOREYS):
        opaque = sorted(w.id for w in office.walls if w.storey == storey.id and not w.is_glass)
        built = [e for t in schedule.tasks if t.name.startswith(f"{storey.name} –") for e in t.elements]
        assert sorted(built) == opaque  # each once
    south_east = schedule.task("Level 1 – cloisons sud-est").elements
    assert late and set(late) < set(south_east) and len(late) == len(south_east) // 2
    model = ifcopenshell.open(str(site))
    walls = {w.GlobalId for w in model.by_type("IfcWall")} | {w.GlobalId for w in model.by_type("IfcWallStandardCase")}
    assert walls == {w.id for w in office.walls} - set(late)
