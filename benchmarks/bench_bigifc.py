"""Big real models: ``bimnav.load_building`` on the big IFC4 files of ``make_big_ifc.py`` against IfcOpenShell's
iterator with the same settings, time and peak memory, each case in a process of its own.

    python benchmarks/bench_bigifc.py FILE.ifc [FILE.ifc ...] [--repeat N] [--storey NAME] [--cases open,peer,load]

Cases, each a fresh Python process (so its peak resident memory is its own), interleaved over ``--repeat``
rounds; the table gives the median time, the median processor time (all threads) and the peak memory:

- ``open``: ``ifcopenshell.open`` alone: what IfcOpenShell holds for the opened file;
- ``peer``: opened, then ``ifcopenshell.geom.iterator`` over the walls, spaces and doors with bimnav's
  meshing settings (no opening subtraction, no normals) on every core (``os.cpu_count()``);
- ``load``: ``load_building`` of the whole building, not from the cache;
- ``storey``: ``load_building(storey=...)``: one storey, as ``map --storey`` and ``serve --storey`` read it;
- ``stored``: ``load_building`` with the building cache on, in the run's own cache folder: in the first
  round the model is not in it, so this is a read and the building stored (later rounds open it from there);
- ``later`` (``--later``, once, after the rounds): the steps after the import on the cached building: the
  semantic map (the hypergraph), the room planner and a route between two rooms of the one-storey case's
  storey, that storey's occupancy grid, and ``bimnav inspect`` and ``bimnav map --storey`` as new processes.

Goals (issue 42): load ≤ 0.5 × peer, load's peak memory ≤ 1.5 × open's, storey ≤ 0.25 × load. With several
files the time and memory of ``load`` are fitted against the file size on log-log axes (the exponent; goal ≤ 1.1).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES = ("open", "peer", "load", "storey", "stored")
HERE = Path(__file__).resolve().parent


def _case(name: str, path: Path, storey: str | None) -> None:
    """Run one case in this process and print its seconds and peak resident memory (MB) as JSON."""
    start = time.perf_counter()
    if name in ("open", "peer"):
        import ifcopenshell
        import ifcopenshell.geom

        model = ifcopenshell.open(str(path))
        if name == "peer":
            products = [*model.by_type("IfcWall"), *model.by_type("IfcSpace"), *model.by_type("IfcDoor")]
            settings = ifcopenshell.geom.settings()
            settings.set("disable-opening-subtractions", True)
            settings.set("no-normals", True)
            iterator = ifcopenshell.geom.iterator(settings, model, os.cpu_count() or 1, include=products)
            if iterator.initialize():
                while True:
                    iterator.get()
                    if not iterator.next():
                        break
    else:
        from bimnav.ifc import load_building

        load_building(path, progress=False, cache=name == "stored", storey=storey if name == "storey" else None)
    seconds = time.perf_counter() - start
    usage = resource.getrusage(resource.RUSAGE_SELF)
    # the processor time of all its threads, the start and imports included: on a shared machine the wall
    # time of a process with one busy thread grows with the load more than that of one waiting on others
    print(json.dumps({"s": seconds, "peak_mb": usage.ru_maxrss / 1024.0, "cpu_s": usage.ru_utime + usage.ru_stime}))


def _later(path: Path, storey: str | None) -> None:
    """Time the steps after the import on the cached building; print them as JSON (seconds)."""
    from bimnav.ifc import load_building
    from bimnav.navigation import Site
    from bimnav.semantic import RoomPlanner, build_semantic_map

    times: dict[str, float] = {}

    def timed(name, run):
        start = time.perf_counter()
        value = run()
        times[name] = time.perf_counter() - start
        return value

    building = timed("open from the cache (stored by the stored case)", lambda: load_building(path, progress=False))
    semantic_map = timed("semantic map (hypergraph)", lambda: build_semantic_map(building))
    planner = timed("room planner", lambda: RoomPlanner(semantic_map))
    level = building.storey(storey).id if storey else building.storeys[0].id
    # two rooms of the storey (another storey of these towers is up the stairs, which the robot does not climb)
    linked = sorted({room for door in building.doors if len(door.spaces) == 2 and door.storey == level
                     for room in door.spaces})
    timed("first route (planner's arrays made)", lambda: planner.route(linked[0], linked[-1]))
    timed("route query", lambda: planner.route(linked[-1], linked[0]))
    timed("one storey's grid", lambda: Site(building).grid(level))
    env = os.environ | {"PYTHONPATH": str(HERE.parent / "src")}
    timed("bimnav inspect (new process)", lambda: subprocess.run(
        [sys.executable, "-m", "bimnav", "inspect", str(path)], check=True, capture_output=True, env=env))
    with tempfile.TemporaryDirectory() as out:
        timed("bimnav map --storey (new process)", lambda: subprocess.run(
            [sys.executable, "-m", "bimnav", "map", str(path), "-o", out, "--storey", storey or building.storeys[0].name],
            check=True, capture_output=True, env=env))
    print(json.dumps(times))


def plot(results: dict[Path, dict[str, dict[str, float]]], out: Path) -> None:
    """Time and peak memory of the whole read against the file size, log-log, with the peer's time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = [p.stat().st_size / 1e6 for p in results]
    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for case, style in (("load", "o-"), ("peer", "s--"), ("storey", "^-")):
        if all(case in r for r in results.values()):
            left.loglog(sizes, [r[case]["s"] for r in results.values()], style, label=case)
    for case, style in (("load", "o-"), ("open", "s--")):
        if all(case in r for r in results.values()):
            right.loglog(sizes, [r[case]["peak_mb"] for r in results.values()], style, label=case)
    left.set(xlabel="IFC file (MB)", ylabel="time (s)", title="time against file size")
    right.set(xlabel="IFC file (MB)", ylabel="peak resident memory (MB)", title="memory against file size")
    for axes in (left, right):
        axes.legend()
        axes.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(out, dpi=100)


def _run(name: str, path: Path, storey: str | None) -> dict[str, float]:
    command = [sys.executable, __file__, str(path), "--case", name]
    if storey:
        command += ["--storey", storey]
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _first_storey(path: Path) -> str:
    """The name of the first storey with spaces (what a user would pick)."""
    import ifcopenshell

    model = ifcopenshell.open(str(path))
    for storey in model.by_type("IfcBuildingStorey"):
        if any(o.is_a("IfcSpace") for rel in storey.IsDecomposedBy for o in rel.RelatedObjects):
            return str(storey.Name)
    return str(model.by_type("IfcBuildingStorey")[0].Name)


def measure(path: Path, *, repeat: int, storey: str | None,
            cases: tuple[str, ...] = CASES) -> dict[str, dict[str, float]]:
    """Median seconds and the largest peak memory of each of ``cases`` on ``path``, interleaved over the rounds."""
    samples: dict[str, list[dict[str, float]]] = {name: [] for name in cases}
    for _ in range(repeat):
        for name in cases:
            samples[name].append(_run(name, path, storey))
            print(f"  {path.name} {name}: {samples[name][-1]['s']:.2f} s ({samples[name][-1]['cpu_s']:.2f} s of "
                  f"processor), {samples[name][-1]['peak_mb']:.0f} MB, "
                  f"load average {os.getloadavg()[0]:.1f}", file=sys.stderr, flush=True)
    return {name: {"s": statistics.median(r["s"] for r in runs), "peak_mb": max(r["peak_mb"] for r in runs),
                   "cpu_s": statistics.median(r["cpu_s"] for r in runs)} for name, runs in samples.items()}


def exponent(sizes: list[float], values: list[float]) -> float:
    """The slope of log(value) against log(size), least squares."""
    xs, ys = [math.log(s) for s in sizes], [math.log(v) for v in values]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--storey", help="the storey the one-storey case reads (default: the first with spaces)")
    parser.add_argument("--later", action="store_true", help="also time the steps after the import")
    parser.add_argument("--cases", default=",".join(CASES), help="the cases to run, comma-separated (default: all)")
    parser.add_argument("--case", choices=(*CASES, "later"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case == "later":
        _later(args.files[0], args.storey)
        return
    if args.case:
        _case(args.case, args.files[0], args.storey)
        return
    results = {}
    with tempfile.TemporaryDirectory(prefix="bench-bigifc-") as cache:
        os.environ["BIMNAV_CACHE_DIR"] = cache  # a cache of the run's own, gone after it
        later = {}
        for path in args.files:
            storey = args.storey or _first_storey(path)
            results[path] = measure(path, repeat=args.repeat, storey=storey, cases=tuple(args.cases.split(",")))
            if args.later:
                later[path] = _run("later", path, storey)
    print(f"\nBig models ({os.cpu_count()} cores, median of {args.repeat}, each case a process of its own)")
    print(f"  {'file':<14} {'MB':>6} {'case':<8} {'median s':>9} {'cpu s':>8} {'peak MB':>8} {'ratio':>7}")
    for path, cases in results.items():
        size = path.stat().st_size / 1e6
        for name, r in cases.items():
            reference = {"load": "peer", "storey": "load", "stored": "load"}.get(name)
            ratio = f"{r['s'] / cases[reference]['s']:7.3f}" if reference in cases else ""
            print(f"  {path.name:<14} {size:6.1f} {name:<8} {r['s']:9.2f} {r['cpu_s']:8.2f} {r['peak_mb']:8.0f} {ratio}")
        if "load" in cases and "open" in cases:
            print(f"  {'':<14} {'':>6} memory: load / open = {cases['load']['peak_mb'] / cases['open']['peak_mb']:.2f}")
    if len(results) >= 2:
        sizes = [p.stat().st_size for p in results]
        for what in ("s", "peak_mb"):
            fit = exponent(sizes, [cases["load"][what] for cases in results.values()])
            print(f"  load {'time' if what == 's' else 'peak memory'} ~ size^{fit:.2f} (goal <= 1.1)")
    print("  goals: load <= 0.5 x peer; load's peak memory <= 1.5 x open's; storey <= 0.25 x load")
    for path, times in later.items():
        print(f"\n  after the import, {path.name}:")
        for name, seconds in times.items():
            print(f"    {name:<50} {seconds:8.3f} s")
    if len(results) >= 2:
        plot(results, HERE / "scale_ifc.png")
        print(f"\n  plot: {HERE / 'scale_ifc.png'}")


if __name__ == "__main__":
    main()
