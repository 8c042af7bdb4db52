"""``bimnav.ifc.load_building`` from the building cache: a model read before opens without importing
IfcOpenShell or the reader (a second of imports), and the same building comes back."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from bimnav.errors import UnknownRoomError
from bimnav.ifc import load_building
from conftest import ROOT, shared_ifc

PROBE = """
import json, sys
from bimnav.ifc import load_building
building = load_building(sys.argv[1], progress=False)
print(json.dumps({"spaces": len(building.spaces), "doors": len(building.doors),
                  "loaded": sorted(m for m in ("ifcopenshell", "bimnav.ifc.reader", "scipy", "numba")
                                   if m in sys.modules)}))
"""


def _probe(path, cache_dir) -> dict:
    env = os.environ | {"BIMNAV_CACHE_DIR": str(cache_dir), "PYTHONPATH": str(ROOT / "src")}
    out = subprocess.run([sys.executable, "-c", PROBE, str(path)], capture_output=True, text=True, env=env,
                         check=True)
    return json.loads(out.stdout)


def test_a_model_read_before_opens_without_importing_ifcopenshell_or_the_reader(tmp_path):
    path = shared_ifc("AC20-FZK-Haus.ifc")
    first = _probe(path, tmp_path / "cache")
    assert "ifcopenshell" in first["loaded"] and "bimnav.ifc.reader" in first["loaded"]
    again = _probe(path, tmp_path / "cache")
    assert again["loaded"] == [] and (again["spaces"], again["doors"]) == (first["spaces"], first["doors"])


def test_one_storey_read_is_the_whole_read_s_storey(load_real):
    whole = load_real("Office_A_20110811.ifc")
    level = whole.storey("Level 2")
    one = load_building(shared_ifc("Office_A_20110811.ifc"), storey=level.id, progress=False, cache=False)
    assert one.storeys == (level,)

    def on_level(items):
        return sorted((i.id, round(i.footprint.area, 6)) for i in items if i.storey == level.id)

    for kind in ("spaces", "walls", "windows", "columns"):
        assert on_level(getattr(one, kind)) == on_level(getattr(whole, kind)), kind
        assert len(getattr(one, kind)) == len(on_level(getattr(one, kind)))
    assert on_level(whole.spaces)
    for kind in ("doors", "openings"):
        assert ({(d.id, d.spaces) for d in getattr(one, kind)}
                == {(d.id, d.spaces) for d in getattr(whole, kind) if d.storey == level.id}), kind


def test_a_storey_the_model_lacks_is_named_with_those_it_has():
    known = r"\(it has: 'Level 1', 'Level 2', 'T/FDN', 'Roof'\)"
    with pytest.raises(UnknownRoomError, match=r"no storey called 'Level 9' in duplex.ifc " + known):
        load_building(shared_ifc("duplex.ifc"), storey="Level 9", cache=False)
