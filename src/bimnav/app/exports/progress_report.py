"""``bimnav progress -o DIR``: progress against the schedule as one HTML page with its pictures beside it,
that any browser opens without bimnav (no script, nothing fetched from elsewhere).

The page holds the survey's tasks (each with its elements by state, its % complete against the plan's,
behind in red), a plan per storey with every scheduled element coloured by its state (built green, not
built red, not observed amber, not judged blue), the progress curve of each task over the survey runs
against its plan (``curves.png``), and a section per task listing its elements, each with its state and
the date it was first seen built.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.dates as mdates  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402

from bimnav.app.exports.survey_report import PX_PER_M, _e, _table  # noqa: E402
from bimnav.building import Building  # noqa: E402
from bimnav.building.schedule import Schedule  # noqa: E402
from bimnav.geometry.polygons import polygon_parts  # noqa: E402
from bimnav.navigation.element_state import BUILT, NOT_BUILT, NOT_JUDGED, NOT_OBSERVED  # noqa: E402

COLOURS = {BUILT: (0.2, 0.65, 0.25), NOT_BUILT: (0.85, 0.1, 0.1), NOT_OBSERVED: (0.95, 0.65, 0.0),
           NOT_JUDGED: (0.45, 0.6, 0.9)}
WORDS = {BUILT: "built", NOT_BUILT: "not built", NOT_OBSERVED: "not observed", NOT_JUDGED: "not judged"}
CURVES = "curves.png"
PLAN_POINTS = 60  # where each plan curve is drawn between its task's planned start and finish


def write_progress_report(building: Building, reports: Sequence[dict], out_dir: str | Path) -> Path:
    """Write ``DIR/index.html`` and its pictures for the last of ``reports`` (each
    :func:`bimnav.app.services.progress.progress` of a survey run, oldest first: the curves' points);
    return the page's path."""
    schedule = building.schedule
    if schedule is None or not reports:
        raise ValueError("a progress report needs a model with a schedule and at least one run's progress")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    report = reports[-1]
    states = {e["id"]: e["state"] for e in report["elements"]}
    count = {s: sum(v == s for v in states.values()) for s in WORDS}
    behind = [t for t in report["tasks"] if t["behind"]]
    parts = [f"<h1>Progress against the schedule: {_e(report['schedule'])}</h1>",
             f"<p>Model: {_e(building.source or building.name)}. Survey run {report['run']}, read on "
             f"{_e(report['date'])}.</p>",
             f"<p>{len(states)} scheduled elements: " + ", ".join(f"{count[s]} {WORDS[s]}" for s in WORDS) +
             f". {len(behind)} of {len(report['tasks'])} tasks behind"
             + (": " + ", ".join(_e(t["name"]) for t in behind) if behind else "") + ".</p>",
             "<h2>Tasks</h2>", _tasks_table(schedule, report["tasks"])]
    names, footprints = _names(building), _footprints(building)
    storeys = {footprints[e][0] for e in states if e in footprints}
    for number, storey in enumerate(building.storeys, start=1):
        if storey.id not in storeys:
            continue
        picture = f"states-{number}.png"
        (out / picture).write_bytes(_plan(building, storey.id, states, footprints))
        parts += [f"<h2>Storey {_e(storey.name)}</h2>", _legend(),
                  f'<img class="states" src="{picture}" alt="each element\'s state on storey {_e(storey.name)}">']
    (out / CURVES).write_bytes(_curves(schedule, reports))
    parts += ["<h2>Progress curves</h2>",
              f"<p>Each task's % complete at each survey run (points) against its plan (line); "
              f"{len(reports)} run(s).</p>", f'<img class="curves" src="{CURVES}" alt="progress curve per task">']
    by_task: dict[str, list[dict]] = {}
    for element in report["elements"]:
        by_task.setdefault(element["task"], []).append(element)
    parts.append("<h2>Elements by task</h2>")
    for task in report["tasks"]:
        own = by_task.get(task["id"], [])
        if not own:
            continue
        rows = [(names.get(e["id"], ""), e["id"], e["class"], WORDS[e["state"]], e["first_seen_built"] or "—")
                for e in own]
        parts += [f'<section class="task" id="task-{_e(task["identification"] or task["id"])}">'
                  f"<h3>{_e(task['identification'])} {_e(task['name'])}</h3>",
                  _table(("Element", "GlobalId", "Class", "State", "First seen built"), rows), "</section>"]
    page = out / "index.html"
    page.write_text(_PAGE.format(title=_e(f"Progress: {report['schedule']}"), body="\n".join(parts)),
                    encoding="utf-8")
    return page


def _tasks_table(schedule: Schedule, tasks: Sequence[dict]) -> str:
    depth = {t.id: 0 for t in schedule.tasks}
    for task in schedule.tasks:  # parents before their subtasks
        if task.parent is not None:
            depth[task.id] = depth[task.parent] + 1
    head = "".join(f"<th>{h}</th>" for h in ("Task", "Planned", "Elements", "Built", "Not built", "Not observed",
                                             "Not judged", "% complete", "% planned", "Actual", ""))
    rows = []
    for t in tasks:
        done = "—" if t["percent_complete"] is None else f"{t['percent_complete']:.0f} %"
        if t.get("basis") == "extrapolated":  # from the part of its measured length seen, standing for the rest
            done += f" (of the {100 * t['observed_share']:.0f} % seen)"
        planned = f"{(t['planned_start'] or '?')[:10]} – {(t['planned_finish'] or '?')[:10]}"
        actual = f"{(t['actual_start'] or '…')[:10]} – {(t['actual_finish'] or '…')[:10]}" if t["actual_start"] else ""
        cells = (f"{'&nbsp;' * 4 * depth.get(t['id'], 0)}{_e(t['identification'])} {_e(t['name'])}", _e(planned),
                 t["elements"], t["built"], t["not_built"], t["not_observed"], t["not_judged"], done,
                 f"{t['planned_percent']:.0f} %", _e(actual), "behind" if t["behind"] else "")
        rows.append(f'<tr class="{"behind" if t["behind"] else "on-time"}">'
                    + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return f'<table id="tasks"><thead><tr>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table>'


def _legend() -> str:
    return "<p>" + " ".join(f'<span style="color:rgb{tuple(int(255 * c) for c in COLOURS[s])}">■ {WORDS[s]}</span>'
                            for s in WORDS) + "</p>"


def _names(building: Building) -> dict[str, str]:
    return {e.id: e.name for group in (building.walls, building.columns, building.windows, building.doors)
            for e in group}


def _footprints(building: Building) -> dict[str, tuple[str | None, object]]:
    return {e.id: (e.storey, e.footprint) for group in (building.walls, building.columns, building.windows,
                                                         building.doors) for e in group}


def _plan(building: Building, storey: str, states: dict[str, str],
          every: dict[str, tuple[str | None, object]]) -> bytes:
    """The storey's plan, its rooms and elements and a metre round: its rooms outlined, the walls not
    scheduled in grey, each scheduled element filled with its state's colour (the page gives the legend)."""
    footprints = {e: fp for e, (s, fp) in every.items() if s == storey}
    shapes = [s.footprint for s in building.spaces_on(storey)] + list(footprints.values())
    bounds = np.array([shape.bounds for shape in shapes if not shape.is_empty])
    x0, y0 = bounds[:, :2].min(axis=0) - 1
    x1, y1 = bounds[:, 2:].max(axis=0) + 1
    fig, ax = plt.subplots(figsize=((x1 - x0) * PX_PER_M / 100, (y1 - y0) * PX_PER_M / 100), dpi=100)
    for space in building.spaces_on(storey):
        for polygon in polygon_parts(space.footprint):
            ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor="white",
                                      edgecolor=(0.3, 0.5, 0.9), linewidth=0.6))
    for element, footprint in footprints.items():
        state = states.get(element)
        colour = COLOURS[state] if state is not None else (0.35, 0.35, 0.35)
        for polygon in polygon_parts(footprint):
            ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor=colour,
                                      edgecolor=colour, linewidth=1.5 if state is not None else 0.5))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)
    return _png(fig)


def _curves(schedule: Schedule, reports: Sequence[dict]) -> bytes:
    """A panel per task: its % complete at each run's date against the plan's % over its planned span."""
    tasks = schedule.tasks
    cols = min(4, len(tasks))
    rows = (len(tasks) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), squeeze=False)
    dates = [datetime.fromisoformat(r["date"]) for r in reports]
    for ax, task in zip(axes.flat, tasks):
        start, finish = schedule.span(task.id)
        if start is not None and finish is not None:
            span = finish - start
            times = [start + span * (i / (PLAN_POINTS - 1)) for i in range(PLAN_POINTS)]
            times = [min(start, *dates) - (span / 10)] + times + [max(finish, *dates) + (span / 10)]
            ax.plot(times, [schedule.planned_percent(task.id, t) for t in times], color="grey", label="plan")
        points = [(d, t["percent_complete"]) for d, r in zip(dates, reports) for t in r["tasks"]
                  if t["id"] == task.id and t["percent_complete"] is not None]
        if points:
            ax.plot(*zip(*points), marker="o", color=COLOURS[BUILT], label="surveyed")
        ax.axvline(dates[-1], color="black", linestyle=":", linewidth=0.8)  # the report's day
        ax.set_title(f"{task.identification} {task.name}"[:40], fontsize=8)
        ax.set_ylim(-5, 105)
        ax.xaxis.set_major_locator(mdates.AutoDateLocator(maxticks=4))
        ax.xaxis.set_major_formatter(mdates.DateFormatter("%d %b"))
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(tasks):]:
        ax.set_axis_off()
    axes.flat[0].legend(fontsize=6, loc="upper left")
    fig.supylabel("% complete", fontsize=8)
    fig.tight_layout()
    return _png(fig)


def _png(fig) -> bytes:
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=100)
    plt.close(fig)
    return out.getvalue()


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em}}
img{{max-width:100%;border:1px solid #ccc}}table{{border-collapse:collapse;margin:.5em 0}}
td,th{{border:1px solid #ccc;padding:2px 8px;text-align:left}}tr.behind td{{color:#d91a1a}}
section.task{{margin:1em 0}}</style>
</head><body>
{body}
</body></html>
"""
