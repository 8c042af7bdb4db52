"""``bimnav export-3d`` against IfcOpenShell's own iterator over the same elements.

The peer opens the file and meshes the elements the export draws (``bimnav.ifc.bodies.body_elements``:
every IfcElement with a representation, but openings and virtual elements) with the export's settings
(openings not subtracted, no normals, as many threads as cores), and reads each shape's vertices and
faces; bimnav does the whole export: the file opened and checked, the same meshing, storeys and
materials read, the GLB written. Goal: bimnav's median ≤ 1.5 × the peer's.

    python benchmarks/bench_export3d.py [FILE.ifc] [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom

from _timing import compare, print_table
from bimnav.app.exports.gltf import write_gltf
from bimnav.ifc.bodies import body_elements, read_bodies

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"
PEER = "peer: ifcopenshell.geom.iterator, same elements, settings"


def plain_iterator(path: Path) -> int:
    model = ifcopenshell.open(str(path))
    settings = ifcopenshell.geom.settings()
    settings.set("disable-opening-subtractions", True)
    settings.set("no-normals", True)
    iterator = ifcopenshell.geom.iterator(settings, model, os.cpu_count() or 1, include=body_elements(model))
    count = 0
    if iterator.initialize():
        while True:
            shape = iterator.get()
            count += len(shape.geometry.verts) + len(shape.geometry.faces)
            if not iterator.next():
                break
    return count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-export3d-") as out:
        glb = Path(out) / "building.glb"
        medians = compare({PEER: lambda: plain_iterator(args.file),
                           "bimnav export-3d (read_bodies + write_gltf)": lambda: write_gltf(read_bodies(args.file), glb)},
                          repeat=args.repeat)
    print_table(f"export-3d of {args.file.name}", medians, reference=PEER, goal="bimnav ratio <= 1.5")


if __name__ == "__main__":
    main()
