"""Import speed: ``bimnav.load_building`` against a plain ``ifcopenshell.geom.iterator``.

The peer opens the file and meshes the same walls, spaces and doors, in two rows: with IfcOpenShell's
default settings (one thread, openings subtracted) — what a straightforward importer would do — and
with the settings bimnav's own meshing uses (openings not subtracted, no normals, as many threads as
cores), which compares like with like. bimnav reads everything (also windows, columns, stairs,
curtain walls, materials, links) from the same path. Goal: bimnav's median ≤ 0.5 × the peer's with
default settings; the same-settings row says how much of that is the settings. The last row is the
model opened again, unchanged: from bimnav's building cache (``bimnav.ifc.cache``), not read; and what a
user waits for then: ``bimnav inspect`` of the model as a new process, its building and its islands read
from the cache (Python's start and imports included).

    python benchmarks/bench_import.py [FILE.ifc] [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import ifcopenshell
import ifcopenshell.geom

from _timing import compare, print_table
from bimnav.ifc import load_building

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"


def plain_iterator(path: Path, *, like_bimnav: bool = False) -> int:
    """Mesh the walls, spaces and doors; ``like_bimnav``: with the settings of ``bimnav.ifc.shapes.kernel_meshes``."""
    model = ifcopenshell.open(str(path))
    products = [*model.by_type("IfcWall"), *model.by_type("IfcSpace"), *model.by_type("IfcDoor")]
    settings = ifcopenshell.geom.settings()
    threads = 1
    if like_bimnav:
        settings.set("disable-opening-subtractions", True)
        settings.set("no-normals", True)
        threads = os.cpu_count() or 1
    iterator = ifcopenshell.geom.iterator(settings, model, threads, include=products)
    count = 0
    if iterator.initialize():
        while True:
            iterator.get()
            count += 1
            if not iterator.next():
                break
    return count


def _inspect(path: Path) -> None:
    """``bimnav inspect PATH`` in a process of its own (the cache folder: this run's, in the environment)."""
    subprocess.run([sys.executable, "-m", "bimnav", "inspect", str(path)], check=True, stdout=subprocess.DEVNULL)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-import-") as cache:
        os.environ["BIMNAV_CACHE_DIR"] = cache  # a cache of the run's own, gone after it
        medians = compare(
            {
                "peer: ifcopenshell.geom.iterator (walls, spaces, doors)": lambda: plain_iterator(args.file),
                "peer, bimnav's settings (no openings, no normals, all cores)":
                    lambda: plain_iterator(args.file, like_bimnav=True),
                "bimnav.load_building (whole building)":
                    lambda: load_building(args.file, progress=False, cache=False),
                "bimnav.load_building, opened again (its cache)": lambda: load_building(args.file, progress=False),
                "bimnav inspect, a new process, from its cache": lambda: _inspect(args.file),
            },
            repeat=args.repeat,
        )
    print_table(f"Import of {args.file.name}", medians,
                reference="peer: ifcopenshell.geom.iterator (walls, spaces, doors)", goal="bimnav ratio <= 0.5")
    same = medians["peer, bimnav's settings (no openings, no normals, all cores)"]
    print(f"  like with like: bimnav / peer with bimnav's settings = "
          f"{medians['bimnav.load_building (whole building)'] / same:.3f}")


if __name__ == "__main__":
    main()
