"""Simulation speed: whole missions in the digital twin, pinned to one core.

Demo building, CORRIDOR OUEST → CORRIDOR EST (and back through BUREAU 201 for a second mission
shape), lidar at 10 Hz (360 beams, glass model), control at 20 Hz, a person walking. The peer is
the wall clock: the goal is ≥ 150 simulated seconds per wall-clock second for the simulator alone
(``--localization truth``: the runtime steers on the simulator's truth) and ≥ 60 with the
localization bridge in the loop (the default, as ``bimnav simulate`` runs), median of several seeds.

    python benchmarks/bench_sim.py [--seeds N] [--localization bridge|pf|naive|truth]
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

from bimnav.app.services.simulate import SimulationRequest, simulate  # noqa: E402
from bimnav.ifc import load_building  # noqa: E402
from bimnav.ifc.demo import write_demo_building  # noqa: E402
from bimnav.navigation import Localization  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--localization", choices=[m.value for m in Localization], default=Localization.BRIDGE.value,
                        help="what the runtime steers on (default: the bridge, as bimnav simulate)")
    args = parser.parse_args()
    localization = Localization(args.localization)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    with tempfile.TemporaryDirectory() as folder:
        building = load_building(write_demo_building(Path(folder) / "demo.ifc"))
    # compile and warm up
    simulate(building, SimulationRequest("CORRIDOR OUEST", "CORRIDOR NORD", localization=localization))
    print(f"\n{'mission':<44} {'seed':>4} {'sim s':>8} {'wall s':>8} {'× real time':>12}")
    speedups = []
    for start, goal in (("CORRIDOR OUEST", "CORRIDOR EST"), ("CORRIDOR EST", "BUREAU 201")):
        for seed in range(args.seeds):
            report, _ = simulate(building, SimulationRequest(start, goal, seed=seed, localization=localization))
            speedup = report.sim_time_s / report.wall_time_s
            speedups.append(speedup)
            print(f"{start + ' -> ' + goal:<44} {seed:>4} {report.sim_time_s:8.1f} {report.wall_time_s:8.3f} "
                  f"{speedup:12.1f}   {report.outcome}")
    print("\n  peer: the wall clock (1.0× real time)")
    print(f"  bimnav simulator, localization {localization.value}, median over {len(speedups)} missions: "
          f"{statistics.median(speedups):.1f}× real time")
    alone = localization == Localization.TRUTH
    print(f"  goal: >= {150 if alone else 60}× real time on one core "
          f"({'the simulator alone' if alone else 'the localization in the loop'})")


if __name__ == "__main__":
    main()
