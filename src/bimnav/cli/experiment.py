"""``bimnav experiment``: one of the paper's experiments reproduced as a report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bimnav.cli import count
from bimnav.cli._context import print_json
from bimnav.errors import BimnavError

NAMES = ("uwb", "glass", "hazard", "coverage", "study", "missions", "as-built", "survey-changes", "progress", "all")


def add_parser(commands: argparse._SubParsersAction) -> None:
    experiment = commands.add_parser("experiment", help="reproduce one of the paper's experiments as a report")
    experiment.add_argument("name", choices=NAMES,
                            help="uwb: Table 1 and Fig. 9 in the simulated test room; glass: Fig. 10; hazard: "
                                 "Fig. 11; coverage: Fig. 12; study: Tables 2-3 with simulated operators; missions: random "
                                 "trips on real floors; as-built: the as-built demo's deviations found by whole survey tours, "
                                 "over --seeds seeds (not in all); survey-changes: the 5-run as-built series surveyed run "
                                 "after run and the change report scored against its truth, over --seeds seeds (not "
                                 "in all); progress: the scheduled demo's weekly build series surveyed week after week, each "
                                 "element's state and each task's %% complete scored against its truth, over --seeds "
                                 "seeds, and Office_A given a schedule by storey and zone (not in all); "
                                 "all: every one, into DIR/<name>/ with DIR/README.md")
    experiment.add_argument("--out", required=True, type=Path, metavar="DIR")
    experiment.add_argument("--seed", type=int, default=0, help="uwb: the seed")
    experiment.add_argument("--seeds", type=count, default=10,
                            help="glass: how many seeds per mode; uwb: Table 1 and the active survey over seeds "
                                 "0 … N-1; hazard: the missions with the zone over seeds 0 … N-1; "
                                 "as-built, survey-changes, progress: how many seeds (0, 1, …)")
    experiment.add_argument("--sweep-draws", type=int, default=2, metavar="N",
                            help="uwb: the radio model's sensitivity sweep hears the drive again N times a value "
                                 "(0: no sweep)")
    experiment.add_argument("--operators", type=int, default=8, help="study: how many simulated operators")
    experiment.add_argument("--pairs", type=count, default=20,
                            help="missions: how many random pairs of rooms per building")
    experiment.add_argument("--office-a", type=Path, metavar="IFC",
                            help="hazard, coverage, progress: Office_A_20110811.ifc (found in ../shared/ifc if omitted)")
    experiment.add_argument("--json", action="store_true", help="print the summary (DIR/summary.json) as JSON")
    experiment.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from bimnav.experiments.runner import run_all, run_experiment

    if args.office_a is not None and not args.office_a.exists():
        raise BimnavError(f"{args.office_a}: no such file")
    if args.sweep_draws < 0:
        raise BimnavError(f"--sweep-draws must be 0 or more, got {args.sweep_draws}")
    options = {"seeds": args.seeds, "seed": args.seed, "operators": args.operators, "office_a": args.office_a,
               "pairs": args.pairs, "sweep_draws": args.sweep_draws}
    if args.name == "all":
        summary = run_all(args.out, **options)
        if args.json:
            print_json(summary)
        else:
            print(f"report in {args.out / 'README.md'}")
        return 0
    print(f"running the {args.name} experiment…", file=sys.stderr)
    summary = run_experiment(args.name, args.out, **options)
    if args.json:
        print_json(summary)
        return 0
    _print_summary(args.name, summary)
    print(f"report in {args.out / (args.name + '.md')}")
    return 0


def _print_summary(name: str, summary: dict) -> None:
    """The experiment's headline figures, for those that have some."""
    if name == "glass":
        from bimnav.experiments.glass import MODES

        for mode, s in ((m, summary[m]) for m in MODES):
            print(f"{mode:<7} RMSE glass {s['rmse_glass_m']:.3f} m, elsewhere {s['rmse_elsewhere_m']:.3f} m, "
                  f"jumps > 0.5 m: {s['jumps_over_0_5m']}, missions {s['missions_succeeded']}/{s['seeds']}")
    elif name == "missions":
        for entry in summary["buildings"].values():
            print(f"{entry['model']:<32} {entry['succeeded']}/{entry['runs']} missions succeeded, "
                  f"{entry['collisions']} collisions")
    elif name == "survey-changes":
        for seed, entry in summary["seeds"].items():
            series, unchanged = entry["series"], entry["unchanged"]
            print(f"seed {seed}: precision {series['precision']:.2f}, recall {series['recall']:.2f} "
                  f"({series['correct']}/{series['reported']} reported, {series['recalled']}/{series['known']} known); "
                  f"unchanged series: {unchanged['reported']} reported")
    elif name == "progress":
        from bimnav.experiments.progress_series import WITHIN_POINTS

        for seed, entry in summary["seeds"].items():
            r = entry["rates"]
            print(f"seed {seed}: {r['verdicts']}/{r['judged']} judged elements seen; precision built "
                  f"{r['precision_built']:.3f}, not built {r['precision_not_built']:.3f}; recall built "
                  f"{r['recall_built']:.3f}, not built {r['recall_not_built']:.3f}; tasks within "
                  f"{WITHIN_POINTS:.0f} points {r['tasks_within']}/{r['tasks']}")
    elif name == "uwb":
        print(f"mean error x {summary['mean_error_x_m']:.3f} m, y {summary['mean_error_y_m']:.3f} m "
              f"(paper: 0.119 / 0.115 m)")
