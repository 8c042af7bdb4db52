"""``bimnav changes``: what changed between two survey runs, as one HTML page with a plan per storey
(new in red, still there in orange, resolved in green, an asset's move as an arrow) and a table of the
changes; any browser opens it, without bimnav or a network."""

from __future__ import annotations

import html
import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch  # noqa: E402
from shapely import wkt  # noqa: E402

from bimnav.app.exports.survey_report import PX_PER_M  # noqa: E402
from bimnav.app.sanitize import plot_text, shown  # noqa: E402
from bimnav.app.services.changes import Change  # noqa: E402
from bimnav.building import Building  # noqa: E402
from bimnav.geometry.polygons import polygon_parts  # noqa: E402

COLOURS = {"new": (0.85, 0.1, 0.1), "still": (0.95, 0.55, 0.0), "resolved": (0.1, 0.6, 0.2)}


def write_changes_report(building: Building, since: dict, until: dict, changes: list[Change], out_dir: Path) -> Path:
    """DIR/index.html and its plans; returns the page's path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    labels = {s.id: s.label for s in building.spaces}
    sections = []
    for number, storey in enumerate(s for s in building.storeys if any(building.spaces_on(s.id))):
        picture = f"changes-{number}.png"
        (out_dir / picture).write_bytes(_plan(building, storey.id, changes))
        sections.append(f"<h2>{_e(storey.name)}</h2><img src=\"{picture}\" alt=\"changes on {_e(storey.name)}\">")
    rows = "".join(
        f"<tr class=\"{_e(c.status)}\"><td>{_e(c.status)}</td><td>{_e(c.kind)}</td>"
        f"<td>{_e(c.element or c.asset or '')}</td><td>{_e(labels.get(c.room or '', c.room or ''))}</td>"
        f"<td>{_e(_evidence(c))}</td></tr>" for c in changes)
    page = _PAGE.format(since=since["run"], until=until["run"], count=len(changes), sections="".join(sections),
                        rows=rows or "<tr><td colspan=\"5\">no change</td></tr>")
    path = out_dir / "index.html"
    path.write_text(page, encoding="utf-8")
    return path


def _plan(building: Building, storey: str, changes: list[Change]) -> bytes:
    spaces = list(building.spaces_on(storey))
    x0, y0, x1, y1 = np.array([s.footprint.bounds for s in spaces]).T
    x0, y0, x1, y1 = x0.min() - 1, y0.min() - 1, x1.max() + 1, y1.max() + 1
    fig, ax = plt.subplots(figsize=((x1 - x0) * PX_PER_M / 100, (y1 - y0) * PX_PER_M / 100), dpi=100)
    for space in spaces:
        for polygon in polygon_parts(space.footprint):
            ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor="white",
                                      edgecolor=(0.3, 0.5, 0.9), linewidth=0.8))
    for wall in building.walls:
        if wall.storey == storey:
            for polygon in polygon_parts(wall.footprint):
                ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor=(0.2, 0.2, 0.2)))
    for change in changes:
        colour = COLOURS[change.status]
        if change.footprint_wkt:
            shape = wkt.loads(change.footprint_wkt)
            for polygon in polygon_parts(shape) if shape.geom_type in ("Polygon", "MultiPolygon") else []:
                ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor=(*colour, 0.5),
                                          edgecolor=colour, linewidth=2))
            point = shape.representative_point()
            ax.text(point.x + 0.3, point.y + 0.3, plot_text(change.kind), fontsize=6, color=colour)
        elif change.kind == "asset_moved":
            (fx, fy), (tx, ty) = change.evidence["from"], change.evidence["to"]
            ax.annotate("", xy=(tx, ty), xytext=(fx, fy), arrowprops={"arrowstyle": "->", "color": colour, "lw": 2})
            ax.text(tx + 0.3, ty + 0.3, plot_text(change.asset or ""), fontsize=7, color=colour)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=100)
    plt.close(fig)
    return out.getvalue()


def _evidence(change: Change) -> str:
    return ", ".join(f"{key}: {value}" for key, value in change.evidence.items() if value not in (None, ""))


def _e(value) -> str:
    return html.escape(shown(str(value), max_chars=4000))


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Changes from run {since} to run {until}</title>
<style>body{{font-family:sans-serif;margin:2em}} img{{max-width:100%;border:1px solid #ccc}}
table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:4px 8px}}
tr.new td:first-child{{color:#d91a1a}} tr.still td:first-child{{color:#f28c00}} tr.resolved td:first-child{{color:#1a9933}}
</style></head><body>
<h1>Changes from survey run {since} to run {until}</h1>
<p>{count} change(s): new in red, still there in orange, resolved in green.</p>
{sections}
<h2>Every change</h2>
<table><thead><tr><th>status</th><th>kind</th><th>element or asset</th><th>room</th><th>evidence</th></tr></thead>
<tbody>{rows}</tbody></table>
</body></html>
"""
