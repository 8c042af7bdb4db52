"""Study mode (paper §3.3.3, Tables 2–3): a task, every click logged, the results analysed.

The log is one CSV of events: ``participant, mode, t_s, kind, name, value`` — ``kind`` is
``click`` (``name`` the control clicked) or ``result`` (``completion_time_s``,
``explored_area_m2``, ``hazard_crossings``, ``rooms_visited``; a run that did not finish has results
but no ``completion_time_s``, and is counted apart). ``bimnav study analyze`` reads it
back: Table 2, clicks per minute by type and mode; Table 3, the per-participant differences in
completion time and explored area between the modes, with Wilcoxon signed-rank and paired t-test
p-values. With simulated operators (the experiments), say plainly that they are not people.
"""

from __future__ import annotations

import csv
import io
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bimnav.errors import BimnavError

COLUMNS = ("participant", "mode", "t_s", "kind", "name", "value")


@dataclass
class StudyLog:
    rows: list[tuple] = field(default_factory=list)

    def click(self, participant: str, mode: str, t_s: float, name: str) -> None:
        self.rows.append((participant, mode, round(t_s, 3), "click", name, 1))

    def result(self, participant: str, mode: str, t_s: float, name: str, value: float) -> None:
        self.rows.append((participant, mode, round(t_s, 3), "result", name, value))

    def csv(self) -> str:
        """The log as CSV; a text cell a spreadsheet would run as a formula is quoted (OWASP)."""
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(COLUMNS)
        writer.writerows([tuple(inert(cell) if isinstance(cell, str) else cell for cell in row) for row in self.rows])
        return out.getvalue()


FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def inert(cell: str) -> str:
    """``cell`` as a spreadsheet shows it as text: one starting like a formula gets a leading ``'``.

    >>> inert("=SUM(A1:A9)"), inert("semantic"), inert("'=1")
    ("'=SUM(A1:A9)", 'semantic', "''=1")
    """
    return "'" + cell if cell.startswith(FORMULA_START) or cell.startswith("'") else cell


def _text(cell: str) -> str:
    """What :func:`inert` wrote, back to the text it was."""
    return cell[1:] if cell.startswith("'") and (cell[1:].startswith(FORMULA_START) or cell[1:].startswith("'")) else cell


def read_log(path: str | Path) -> list[dict]:
    path = Path(path)
    if not path.exists():
        raise BimnavError(f"{path}: no such file")
    with path.open(newline="", encoding="utf-8") as stream:
        reader = csv.DictReader(stream)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise BimnavError(f"{path}: not a bimnav study log: missing column(s) {', '.join(missing)}")
        rows = []
        for number, row in enumerate(reader, start=2):
            text = {c: _text((row.get(c) or "").strip()) for c in ("participant", "mode", "kind", "name")}
            for column in ("participant", "mode", "name"):
                if not text[column]:
                    raise BimnavError(f"{path}, line {number}: {column} is empty")
            if text["kind"] not in ("click", "result"):
                raise BimnavError(f"{path}, line {number}: kind must be click or result, got {text['kind']!r}")
            numbers = {}
            for column in ("t_s", "value"):
                try:
                    numbers[column] = float(row[column])
                except (TypeError, ValueError):
                    raise BimnavError(f"{path}, line {number}: {column} is not a number: {row[column]!r}") from None
                if not math.isfinite(numbers[column]):
                    raise BimnavError(f"{path}, line {number}: {column} is not a finite number: {row[column]!r}")
            rows.append(row | text | numbers)
    if not rows:
        raise BimnavError(f"{path}: the study log has no rows")
    return rows


def analyze(rows: list[dict]) -> dict:
    """Table 2 and Table 3 of the paper, computed from a study log."""
    results: dict[tuple[str, str], dict[str, float]] = defaultdict(dict)
    clicks: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for row in rows:
        key = (row["participant"], row["mode"])
        if row["kind"] == "result":
            results[key][row["name"]] = row["value"]
        elif row["kind"] == "click":
            clicks[key][row["name"]] += 1
    finished = {k for k, v in results.items() if "completion_time_s" in v}
    modes = sorted({m for _, m in finished})
    types = sorted({t for k in finished for t in clicks[k]})
    table2: dict[str, dict] = {}
    for mode in modes:
        runs = sorted(k for k in finished if k[1] == mode)  # a set's order would move the last digit
        table2[mode] = {}
        for kind in types + ["all"]:
            per_minute = [(sum(clicks[k].values()) if kind == "all" else clicks[k].get(kind, 0))
                          / (results[k]["completion_time_s"] / 60.0) for k in runs]
            table2[mode][kind] = {"mean": float(np.mean(per_minute)), "sd": float(np.std(per_minute, ddof=1))
                                  if len(per_minute) > 1 else 0.0}
    table3 = {}
    if {"semantic", "basic"} <= set(modes):
        people = sorted({p for p, m in finished if (p, "semantic") in finished and (p, "basic") in finished})
        for metric in ("completion_time_s", "explored_area_m2", "hazard_crossings"):
            semantic = np.array([results[(p, "semantic")].get(metric, np.nan) for p in people])
            basic = np.array([results[(p, "basic")].get(metric, np.nan) for p in people])
            differences = semantic - basic
            entry = {"participants": len(people), "mean_semantic": float(np.mean(semantic)),
                     "mean_basic": float(np.mean(basic)), "mean_difference": float(np.mean(differences))}
            if len(people) >= 2 and np.any(differences != 0):
                from scipy import stats  # here, not at the server's start: a third of a second of imports

                entry["wilcoxon_p"] = float(stats.wilcoxon(semantic, basic).pvalue)
                entry["paired_t_p"] = float(stats.ttest_rel(semantic, basic).pvalue)
            table3[metric] = entry
    unfinished: dict[str, int] = defaultdict(int)  # runs with results but no completion time: a leg failed
    for _, mode in set(results) - finished:
        unfinished[mode] += 1
    return {"table2_clicks_per_minute": table2, "table3_differences": table3,
            "runs": len(finished), "participants": len({p for p, _ in finished}),
            "unfinished_runs": dict(sorted(unfinished.items()))}


def format_tables(analysis: dict) -> str:
    lines = ["Table 2: clicks per minute, by type (mean ± sd over participants)"]
    table2 = analysis["table2_clicks_per_minute"]
    for mode, kinds in table2.items():
        lines.append(f"  {mode}")
        for kind, v in kinds.items():
            lines.append(f"    {kind:<22} {v['mean']:7.2f} ± {v['sd']:.2f}")
    lines += ["", "Table 3: semantic − basic, per participant"]
    for metric, v in analysis["table3_differences"].items():
        tests = (f"Wilcoxon p = {v['wilcoxon_p']:.3g}, paired t p = {v['paired_t_p']:.3g}"
                 if "wilcoxon_p" in v else "no difference to test")
        lines.append(f"  {metric:<20} semantic {v['mean_semantic']:9.2f}  basic {v['mean_basic']:9.2f}  "
                     f"difference {v['mean_difference']:+9.2f}  ({v['participants']} participants; {tests})")
    if not analysis["table3_differences"]:
        lines.append("  (needs participants who did the task in both modes)")
    if analysis.get("unfinished_runs"):
        lines += ["", "Runs not finished (no completion time; left out of both tables): "
                  + ", ".join(f"{mode} {n}" for mode, n in analysis["unfinished_runs"].items())]
    return "\n".join(lines)
