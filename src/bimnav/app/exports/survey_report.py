"""``bimnav report``: the survey for the site engineer, as one HTML page with its pictures beside it, that
any browser opens without bimnav (no script, nothing fetched from elsewhere).

The page holds, per storey with rooms, a plan of the coverage (each room green once the lidar covered
it, with when; grey if never; construction zones hatched red), a plan of the findings (deviations in
orange, newly seen elements in purple, located assets as crosses, each numbered), then a section per
deviation (what, where, the GlobalIds, the confidence, the evidence, a snapshot of the map round it) and
tables of the new elements and the assets.
"""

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

from bimnav.app.exports.bcf import deviation_finding  # noqa: E402
from bimnav.app.exports.bcf_snapshot import snapshot_png  # noqa: E402
from bimnav.app.sanitize import plot_text, shown  # noqa: E402
from bimnav.building import Building  # noqa: E402
from bimnav.errors import BimnavError  # noqa: E402
from bimnav.geometry.polygons import polygon_parts  # noqa: E402
from bimnav.grid import OccupancyGrid  # noqa: E402
from bimnav.navigation import Site  # noqa: E402

PX_PER_M = 20  # the plans' scale: a 42 m floor is 840 pixels wide (plus the grid's padding)
SCANNED = (0.55, 0.85, 0.55)
UNSCANNED = (0.8, 0.8, 0.8)
HAZARD = (0.9, 0.25, 0.25)
DEVIATION = (0.95, 0.55, 0.0)
ELEMENT = (0.55, 0.25, 0.75)


def write_report(site: Site, out_dir: str | Path) -> Path:
    """Write ``index.html`` and its PNG pictures into ``out_dir`` (made if missing); return the page's path."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise BimnavError(f"{out}: not a folder (the report is a page with its pictures)")
    out.mkdir(parents=True, exist_ok=True)
    building = site.building
    parts = [f"<h1>Site survey: {_e(building.name)}</h1>", f"<p>Model: {_e(building.source or building.name)}</p>"]
    deviations = site.deviations()
    elements = site.new_elements()
    assets = site.assets()
    scanned = site.conditions.last_scanned_s
    rooms = [s for s in building.spaces if s.storey is not None]
    parts.append(f"<p>{sum(s.id in scanned for s in rooms)} of {len(rooms)} rooms covered by the lidar; "
                 f"{len(deviations)} deviations from the model; {len(elements)} elements the model lacks; "
                 f"{len(assets)} assets located.</p>")
    for i, storey in enumerate(building.storeys, start=1):
        if not any(s.storey == storey.id for s in rooms):
            continue
        grid = site.grid(storey.id)
        coverage, findings = f"coverage-{i}.png", f"findings-{i}.png"
        (out / coverage).write_bytes(_plan(building, grid, site, findings=False))
        (out / findings).write_bytes(_plan(building, grid, site, findings=True))
        parts += [f"<h2>Storey {_e(storey.name)}</h2>", "<h3>Coverage per room</h3>",
                  f'<img class="coverage" src="{coverage}" alt="coverage of storey {_e(storey.name)}">',
                  _coverage_table(building, storey.id, scanned, site.conditions.hazards, i),
                  "<h3>Findings</h3>", f'<img class="findings" src="{findings}" alt="findings on storey {_e(storey.name)}">']
    parts += _deviation_sections(site, deviations, out)
    parts.append("<h2>Elements the model lacks</h2>")
    parts.append(_table(("", "Where", "Area (m²)", "Scans", "Poses", "Seen (s)"),
                        [(f"E{n}", f"x={e['x']:.2f} m, y={e['y']:.2f} m", f"{e['area_m2']:.2f}", e["scans"], e["poses"],
                          f"{e['first_s']:.1f}–{e['last_s']:.1f}") for n, e in enumerate(elements, start=1)])
                 if elements else "<p>None seen.</p>")
    parts.append("<h2>Assets located</h2>")
    parts.append(_table(("", "Beacon", "Room", "x, y, z (m)", "Std x, y (m)", "Detections"),
                        [(f"A{n}", a["id"], _room_label(building, a["space"]),
                          f"{a['x']:.2f}, {a['y']:.2f}, {a['z']:.2f}", f"{a['std_x']:.2f}, {a['std_y']:.2f}",
                          a["detections"]) for n, a in enumerate(assets, start=1)])
                 if assets else "<p>None located.</p>")
    page = out / "index.html"
    page.write_text(_PAGE.format(title=_e(f"Site survey: {building.name}"), body="\n".join(parts)), encoding="utf-8")
    return page


def _deviation_sections(site: Site, deviations: list, out: Path) -> list[str]:
    """The page's section per deviation, each with a snapshot of the map round it written into ``out``."""
    parts = ["<h2>Deviations from the model</h2>"]
    if not deviations:
        parts.append("<p>None found.</p>")
    building = site.building
    grids: dict[str | None, OccupancyGrid] = {}
    for n, deviation in enumerate(deviations, start=1):
        finding = deviation_finding(building, deviation)
        if deviation.storey not in grids:
            grids[deviation.storey] = site.grid(deviation.storey)
        picture = f"deviation-{n}.png"
        (out / picture).write_bytes(snapshot_png(building, grids[deviation.storey], (deviation.x_m, deviation.y_m),
                                                 finding.half_width_m, highlight=finding.rooms,
                                                 hazards=sorted(site.conditions.hazards)))
        evidence = deviation.evidence
        parts += [f'<section class="deviation" id="deviation-{n}"><h3>D{n}. {_e(finding.title)}</h3>',
                  f"<p>{_e(deviation.summary)}.</p>",
                  f"<p>Confidence {deviation.confidence:.2f}; at x={deviation.x_m:.2f} m, y={deviation.y_m:.2f} m; "
                  f"seen between t={deviation.first_s:.1f} s and t={deviation.last_s:.1f} s; "
                  f"{evidence.get('scans', 0)} scans, {deviation.pose_count} robot poses and "
                  f"{len(evidence.get('points', []))} points kept as evidence.</p>",
                  "<p>IFC GlobalIds: " + ", ".join(f"<code>{_e(g)}</code>" for g in deviation.global_ids) + "</p>",
                  f'<img src="{picture}" alt="the map round deviation D{n}"></section>']
    return parts


def world_to_pixel(grid: OccupancyGrid, x: float, y: float) -> tuple[int, int]:
    """Where world point ``(x, y)`` lies in a plan of ``grid`` (column, row of the picture's pixels)."""
    x0, y0, x1, y1 = grid.frame.bounds
    width, height = _plan_size(grid)
    return int((x - x0) / (x1 - x0) * width), int((y1 - y) / (y1 - y0) * height)


def _plan_size(grid: OccupancyGrid) -> tuple[int, int]:
    x0, y0, x1, y1 = grid.frame.bounds
    return int(round((x1 - x0) * PX_PER_M)), int(round((y1 - y0) * PX_PER_M))


def _plan(building: Building, grid: OccupancyGrid, site: Site, *, findings: bool) -> bytes:
    x0, y0, x1, y1 = grid.frame.bounds
    width, height = _plan_size(grid)
    fig, ax = plt.subplots(figsize=(width / 100, height / 100), dpi=100)
    scanned, hazards = site.conditions.last_scanned_s, site.conditions.hazards
    for space in building.spaces_on(grid.storey):
        colour = SCANNED if space.id in scanned else UNSCANNED
        for polygon in polygon_parts(space.footprint):
            coords = np.asarray(polygon.exterior.coords)
            ax.add_patch(PolygonPatch(coords, closed=True, facecolor=colour if not findings else "white",
                                      edgecolor=(0.3, 0.5, 0.9), linewidth=0.8))
            if space.id in hazards and not findings:
                ax.add_patch(PolygonPatch(coords, closed=True, fill=False, hatch="//", edgecolor=HAZARD, linewidth=0))
        x, y = space.interior_point
        ax.text(x, y + 0.6, plot_text(space.label, max_chars=40), ha="center", va="bottom", fontsize=6, color="navy",
                clip_on=True)
    image = np.zeros(grid.frame.shape + (4,))
    image[grid.occupied] = (0.1, 0.1, 0.1, 1.0)
    ax.imshow(image, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    if findings:
        for n, deviation in enumerate(site.deviations(), start=1):
            _outline(ax, deviation.footprint_wkt, DEVIATION, f"D{n}", deviation.x_m, deviation.y_m)
        for n, element in enumerate(site.new_elements(), start=1):
            _outline(ax, element["footprint_wkt"], ELEMENT, f"E{n}", element["x"], element["y"])
        for n, asset in enumerate(site.assets(), start=1):
            ax.plot([asset["x"]], [asset["y"]], marker="x", markersize=9, markeredgewidth=2.5, color="red")
            ax.text(asset["x"] + 0.3, asset["y"] + 0.3, f"A{n}", fontsize=7, color="red")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_axis_off()
    fig.subplots_adjust(left=0, right=1, bottom=0, top=1)  # the picture is exactly the grid's extent
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=100)
    plt.close(fig)
    return out.getvalue()


def _outline(ax, footprint_wkt: str, colour, label: str, x: float, y: float) -> None:
    shape = wkt.loads(footprint_wkt)
    if shape.geom_type in ("Polygon", "MultiPolygon"):
        for polygon in polygon_parts(shape):
            ax.add_patch(PolygonPatch(np.asarray(polygon.exterior.coords), closed=True, facecolor=(*colour, 0.6),
                                      edgecolor=colour, linewidth=2))
    else:
        ax.plot([x], [y], marker="o", color=colour)
    ax.text(x + 0.4, y + 0.4, plot_text(label), fontsize=8, color=colour, fontweight="bold")


def _coverage_table(building: Building, storey: str, scanned: dict, hazards, number: int) -> str:
    rows = []
    for space in building.spaces_on(storey):
        when = scanned.get(space.id)
        rows.append((space.label, f"{space.area_m2:.1f}", "yes" if when is not None else "no",
                     "" if when is None else f"t={when:.1f} s", "construction zone" if space.id in hazards else ""))
    return _table(("Room", "Area (m²)", "Covered", "Last covered", ""), rows, table_id=f"coverage-{number}")


def _table(header, rows, *, table_id: str | None = None) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>" for row in rows)
    ident = f' id="{table_id}"' if table_id else ""
    return f"<table{ident}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _room_label(building: Building, space_id: str | None) -> str:
    space = next((s for s in building.spaces if s.id == space_id), None)
    return shown(space.label) if space is not None else "—"


def _e(value) -> str:
    """A value as HTML text, cut (a description is some hundred characters; a name from the model, cut where
    it is put in one, a hundred or so)."""
    return html.escape(shown(str(value), max_chars=4000))


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em}}
img{{max-width:100%;border:1px solid #ccc}}table{{border-collapse:collapse;margin:.5em 0}}
td,th{{border:1px solid #ccc;padding:2px 8px;text-align:left}}section.deviation{{margin:1.5em 0}}</style>
</head><body>
{body}
</body></html>
"""
