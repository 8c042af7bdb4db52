"""What changed, night after night: the demo floor's series of site states (``bimnav demo-building
--as-built-series``) surveyed run after run in one site state, the twin planning on the design and driving
in each run's file, and the change report (``bimnav changes``) between consecutive runs scored against
the series' truth; the same for the series that does not change, whose report must list nothing new or
resolved.

The score counts the change items whose status is ``new`` or ``resolved`` and whose kind is a
deviation's or ``new_element`` (the rooms not seen and the assets moved are how the survey went, which the
series does not script). A reported item is correct when a known change of the same run pair has its kind
(for a door, found closed or found blocked: either, the door unusable) and its status and, where the known
change names a model element (the wall not built, the door blocked), the same element GlobalId; else (what
the model lacks: a partition, pallets) a footprint within :data:`bimnav.app.services.changes.SAME_PLACE_M`
of the known one, the rule by which the changes service takes two findings for the same. Several reported
items may match one known change (the two faces of a pallet stack seen as two elements). Precision is the
share of the reported items that are correct, recall the share of the known changes some reported item
matches, each over all the series' run pairs.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from shapely import wkt

from bimnav.app.services.changes import SAME_PLACE_M, compare
from bimnav.app.services.survey import SurveyRequest, run_survey
from bimnav.experiments import paper, parallel
from bimnav.experiments.report import write_section
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building
from bimnav.ifc.demo_series import write_demo_series
from bimnav.navigation import SiteStore
from bimnav.navigation.deviation_record import DOOR_KINDS, KINDS

SCORED_KINDS = (*KINDS, "new_element")
PAPER = paper.section("survey_changes")["text"]


def matches(reported: dict, known: dict) -> bool:
    """Whether change item ``reported`` (as ``bimnav changes --json`` gives it) is the known change ``known``
    (an item of ``truth.json``): the same kind and status, and the same element where the known change
    names one, else footprints within ``SAME_PLACE_M``."""
    if (_family(reported["kind"]), reported["status"]) != (_family(known["kind"]), known["status"]):
        return False
    if known["element"] is not None:
        return reported["element"] == known["element"]
    if not reported.get("footprint_wkt"):
        return False
    return bool(wkt.loads(reported["footprint_wkt"]).distance(wkt.loads(known["footprint_wkt"])) <= SAME_PLACE_M)


def _family(kind: str) -> str:
    """A door found closed and one found blocked are one finding: the door unusable (pallets stacked tight
    against a door return across its opening, as a closed leaf does)."""
    return "door" if kind in DOOR_KINDS else kind


def score(truth: list[dict], reports: list[dict]) -> dict:
    """Precision and recall of the change ``reports`` (``{"since", "until", "changes"}`` each) against the
    ``truth`` (``truth.json``'s ``changes``), over every run pair they share; with the items missed and
    those reported wrongly. Nothing reported scores a precision of 1, nothing to find a recall of 1."""
    reports_by_pair = {(r["since"], r["until"]): r["changes"] for r in reports}
    reported = correct = known_count = recalled = 0
    missed, wrong = [], []
    for pair in truth:
        key = (pair["since"], pair["until"])
        if key not in reports_by_pair:
            raise ValueError(f"no change report for runs {key[0]} → {key[1]}")
        items = [c for c in reports_by_pair[key] if c["status"] in ("new", "resolved") and c["kind"] in SCORED_KINDS]
        known = pair["changes"]
        reported += len(items)
        known_count += len(known)
        for item in items:
            if any(matches(item, k) for k in known):
                correct += 1
            else:
                wrong.append({"since": key[0], "until": key[1]} | item)
        for k in known:
            if any(matches(item, k) for item in items):
                recalled += 1
            else:
                missed.append({"since": key[0], "until": key[1]} | k)
    return {"precision": correct / reported if reported else 1.0, "recall": recalled / known_count if known_count else 1.0,
            "reported": reported, "correct": correct, "known": known_count, "recalled": recalled,
            "missed": missed, "wrong": wrong}


def survey_series(design_path: Path, series_dir: Path, *, seed: int, progress: str = "") -> dict:
    """Survey each run's file of the series in ``series_dir`` in one site state (``series_dir``/site.db,
    made afresh), compare consecutive runs and score them against the series' truth."""
    design = load_building(design_path)
    truth = json.loads((series_dir / "truth.json").read_text(encoding="utf-8"))
    state = series_dir / "site.db"
    state.unlink(missing_ok=True)
    surveys = []
    for run, name in enumerate(truth["files"], start=1):
        started = time.perf_counter()
        result = run_survey(design, SurveyRequest(world=load_building(series_dir / name), seed=seed, state=state))
        surveys.append({"run": result.run, "outcome": result.outcome, "collisions": result.collisions,
                        "rooms_not_reached": [r.label for r in result.rooms if not r.reached],
                        "wall_time_s": round(time.perf_counter() - started, 1)})
        if progress:
            print(f"      {progress}: run {run}/{len(truth['files'])} {result.outcome}", file=sys.stderr, flush=True)
    store = SiteStore(state)
    try:
        records = [r["record"] for r in store.survey_runs()]
    finally:
        store.close()
    reports = [{"since": k, "until": k + 1, "changes": [c.to_dict() for c in compare(records[k - 1], records[k])]}
               for k in range(1, len(records))]
    (series_dir / "changes.json").write_text(json.dumps(reports, indent=1) + "\n", encoding="utf-8")
    return score(truth["changes"], reports) | {"surveys": surveys}


def _one(job: tuple[Path, Path, int, bool]) -> dict:
    design, out, seed, unchanged = job
    series = out / f"seed-{seed}{'-unchanged' if unchanged else ''}"
    write_demo_series(series, seed=seed, unchanged=unchanged)
    return survey_series(design, series, seed=seed, progress=f"seed {seed}{' unchanged' if unchanged else ''}")


def run_survey_changes_experiment(out_dir: Path, *, seeds: tuple[int, ...] = (0, 1, 2, 3, 4)) -> dict:
    """The series of every seed of ``seeds`` and its unchanged twin surveyed and scored into ``out_dir``
    (``survey-changes.md``, ``summary.json``, ``summary.csv``, ``scores.png``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    design = write_demo_building(out_dir / "design.ifc")
    jobs = [(design, out_dir, seed, unchanged) for seed in seeds for unchanged in (False, True)]
    results = parallel.pmap(_one, jobs, label="series surveyed")
    summary: dict = {"seeds": {}}
    rows, csv = [], ["seed,precision,recall,reported,known,unchanged_reported,collisions"]
    for seed, (changed, unchanged) in zip(seeds, zip(results[::2], results[1::2])):
        collisions = sum(s["collisions"] for s in changed["surveys"] + unchanged["surveys"])
        summary["seeds"][seed] = {"series": changed, "unchanged": unchanged}
        rows.append(f"| {seed} | {changed['precision']:.2f} | {changed['recall']:.2f} | {changed['correct']}/"
                    f"{changed['reported']} | {changed['recalled']}/{changed['known']} | {unchanged['reported']} | "
                    f"{collisions} |")
        csv.append(f"{seed},{changed['precision']:.3f},{changed['recall']:.3f},{changed['reported']},"
                   f"{changed['known']},{unchanged['reported']},{collisions}")
    summary["min_precision"] = min(s["series"]["precision"] for s in summary["seeds"].values())
    summary["min_recall"] = min(s["series"]["recall"] for s in summary["seeds"].values())
    summary["unchanged_reported"] = sum(s["unchanged"]["reported"] for s in summary["seeds"].values())
    (out_dir / "summary.csv").write_text("\n".join(csv) + "\n", encoding="utf-8")
    _plot(summary, out_dir / "scores.png")
    markdown = ("# What changed between survey runs\n\n" + (__doc__ or "") + "\n"
                "| seed | precision | recall | correct / reported | found / known | reported, unchanged series | "
                "collisions |\n| --- | --- | --- | --- | --- | --- | --- |\n" + "\n".join(rows) + "\n\n![](scores.png)\n")
    return write_section(out_dir, "survey-changes", markdown, summary, paper=PAPER)


def _plot(summary: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seeds = list(summary["seeds"])
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    width = 0.38
    xs = range(len(seeds))
    ax.bar([x - width / 2 for x in xs], [summary["seeds"][s]["series"]["precision"] for s in seeds], width,
           label="precision")
    ax.bar([x + width / 2 for x in xs], [summary["seeds"][s]["series"]["recall"] for s in seeds], width,
           label="recall")
    ax.axhline(0.9, color="grey", linestyle=":", label="0.9")
    ax.set_xticks(list(xs), [f"seed {s}" for s in seeds])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("share of change items")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
