"""``bimnav.ifc.load_building`` from the building cache: a model read before opens without importing
IfcOpenShell or the reader (a second of imports), and the same building comes back."""

from __future__ import annotations

import json
import os
import subprocess
import sys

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
