"""The connectivity's records (navigation.islands): what the finding returns, read back from a pickle (as
the building cache keeps it) in a process that imports neither SciPy nor the grid."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

from bimnav.navigation import Site
from bimnav.navigation.connectivity import Connectivity, connectivity
from bimnav.navigation.islands import Connectivity as Record
from conftest import ROOT
from small_buildings import two_rooms


def test_the_finding_returns_the_records_and_they_read_back_without_what_made_them(tmp_path):
    found = connectivity(Site(two_rooms()))
    assert Connectivity is Record and isinstance(found, Record)
    assert [island.spaces for island in found.islands] == [("E", "W")] and found.disagreements == ()
    (tmp_path / "kept.pickle").write_bytes(pickle.dumps(found))
    probe = ("import pickle, sys; kept = pickle.loads(open(sys.argv[1], 'rb').read()); "
             "print(kept.islands[0].spaces, sorted(m for m in ('scipy', 'bimnav.grid', 'numba') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe, str(tmp_path / "kept.pickle")], capture_output=True, text=True,
                         env=os.environ | {"PYTHONPATH": str(ROOT / "src")}, check=True)
    assert out.stdout.strip() == "('E', 'W') []"
