"""What ``bimnav inspect`` reports: a Building as JSON-able data and as a readable table."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from bimnav.app.sanitize import MAX_CHARS, shown
from bimnav.building import Building, Door, Schedule, Space
from bimnav.navigation.islands import Connectivity


def building_summary(building: Building, joined: Connectivity | None = None) -> dict[str, Any]:
    """The ``inspect --json`` document (see the CLI reference for its fields); ``joined`` adds
    the room graph's islands and where the grid disagrees."""
    summary = {
        "building": building.name,
        "source": building.source,
        "schema": building.schema,
        "storeys": [{"id": s.id, "name": s.name, "elevation_m": s.elevation_m} for s in building.storeys],
        "spaces": [_space(s) for s in building.spaces],
        "doors": [_door(d) for d in building.doors],
        "openings": [
            {"id": o.id, "label": o.label, "storey": o.storey, "spaces": list(o.spaces),
             "link_source": o.link_source.value, "centre": [round(c, 3) for c in o.centre],
             "width_m": round(o.width_m, 3)}
            for o in building.openings
        ],
        "walls": {
            "count": len(building.walls),
            "glass_count": len(building.glass_walls),
            "curtain_wall_parts": sum(1 for w in building.walls if w.parent is not None),
        },
        "windows": len(building.windows),
        "columns": len(building.columns),
        "assets": [
            {"id": a.id, "name": a.name, "space": a.space, "storey": a.storey,
             "x": a.position[0], "y": a.position[1], "z": a.position[2], "std_x": a.std_m[0], "std_y": a.std_m[1],
             "detections": a.detections, "detected_at": a.detected_at}
            for a in building.assets
        ],
        "vertical_connections": [
            {"id": v.id, "name": v.name, "kind": v.kind, "storey": v.storey, "source": v.source,
             "landings": [{"storey": x.storey, "space": x.space, "point": [round(c, 3) for c in x.point]}
                          for x in v.landings]}
            for v in building.vertical_connections
        ],
        "schedule": schedule_summary(building.schedule),
        "warnings": list(building.warnings),
    }
    if joined is not None:
        summary["connectivity"] = connectivity_summary(joined)
    return summary


def schedule_summary(schedule: Schedule | None) -> dict[str, Any] | None:
    """The ``schedule`` of ``inspect --json``: None where the model has none; each task's ``start`` and
    ``finish`` its own planned dates (ISO 8601, else null), ``elements`` the GlobalIds it builds itself."""
    if schedule is None:
        return None
    return {
        "id": schedule.id, "name": schedule.name, "source": schedule.source,
        "tasks": [{"id": t.id, "name": t.name, "identification": t.identification, "parent": t.parent,
                   "start": _iso(t.start), "finish": _iso(t.finish), "elements": list(t.elements)}
                  for t in schedule.tasks],
    }


def _iso(when: datetime | None) -> str | None:
    return None if when is None else when.isoformat()


def _space(s: Space) -> dict[str, Any]:
    return {
        "id": s.id,
        "name": s.name,
        "long_name": s.long_name,
        "storey": s.storey,
        "area_m2": round(s.area_m2, 2),
        "centroid": [round(c, 3) for c in s.centroid],
        "materials": list(s.wall_materials),
        "glazed": s.glazed_fraction,
        "derived": s.derived,
    }


def _door(d: Door) -> dict[str, Any]:
    return {
        "id": d.id,
        "name": d.name,
        "tag": d.tag,
        "label": d.label,
        "storey": d.storey,
        "spaces": list(d.spaces),
        "link_source": d.link_source.value,
        "centre": [round(c, 3) for c in d.centre],
        "width_m": round(d.width_m, 3),
        "operation": d.operation,
        "swing_space": d.swing_space,
        "one_way": d.one_way,
    }


def connectivity_summary(joined: Connectivity) -> dict[str, Any]:
    return {
        "islands": [{"storey": i.storey, "spaces": list(i.spaces), "apart_on_grid": i.apart_on_grid}
                    for i in joined.islands],
        "disagreements": [{"storey": d.storey, "spaces": list(d.spaces), "passage": d.passage, "reason": d.reason}
                          for d in joined.disagreements],
        "closed_off": list(joined.closed_off),
        "impassable": [{"passage": k, "reason": v} for k, v in joined.impassable.items()],
        "unclimbable": [{"connection": k, "reason": v} for k, v in joined.unclimbable.items()],
    }


def building_table(building: Building, joined: Connectivity | None = None) -> str:
    """A plain-text report for a person at a terminal."""
    # every name from the model is printed as shown() writes it: no escape or control reaches the terminal
    storey_names = {s.id: shown(s.name) for s in building.storeys}
    labels = {s.id: shown(s.label) for s in building.spaces}
    lines = [f"{shown(building.name)}  ({building.schema}, {shown(str(building.source))})", ""]
    lines.append(f"Storeys ({len(building.storeys)})")
    for storey in building.storeys:
        n_spaces = sum(1 for _ in building.spaces_on(storey.id))
        n_doors = sum(1 for d in building.doors if d.storey == storey.id)
        lines.append(f"  {shown(storey.name):<24} {storey.elevation_m:8.2f} m  {n_spaces:4d} spaces  {n_doors:4d} doors")
    derived = sum(s.derived for s in building.spaces)
    lines += ["", f"Spaces ({len(building.spaces)}" + (f", {derived} derived from walls and doors" if derived else "") + ")"]
    if building.spaces:
        lines.append(_row(("Name", "Long name", "Storey", "Area m²", "Glazed", "Wall materials"), (10, 28, 14, 8, 7)))
        for s in building.spaces:
            lines.append(_row((shown(s.name), shown(s.long_name), storey_names.get(s.storey or "", "-"),
                               f"{s.area_m2:.1f}", f"{s.glazed_fraction:.0%}",
                               ", ".join(map(shown, s.wall_materials)) or "-"), (10, 28, 14, 8, 7)))
    else:
        lines.append("  none: this model has no rooms (IfcSpace)")
    lines += ["", f"Doors ({len(building.doors)})"]
    if building.doors:
        lines.append(_row(("Name", "Joins", "Found by", "Width m", "Operation"), (24, 46, 15, 8)))
        for d in building.doors:
            joins = " <-> ".join(labels.get(s, s) for s in d.spaces) or "-"
            operation = shown(d.operation) + (" (one-way)" if d.one_way else "")
            row = (shown(d.name or d.tag or "-"), joins, d.link_source.value, f"{d.width_m:.2f}", operation)
            lines.append(_row(row, (24, 46, 15, 8)))
    if building.openings:
        lines += ["", f"Openings ({len(building.openings)}): ways between spaces with no door"]
        lines.append(_row(("Joins", "Found by", "Width m"), (46, 17)))
        for o in building.openings:
            lines.append(_row((" <-> ".join(labels.get(s, s) for s in o.spaces), o.link_source.value,
                               f"{o.width_m:.2f}"), (46, 17)))
    if building.vertical_connections:
        lines += _connection_lines(building, joined, storey_names, labels)
    if joined is not None:
        lines += _connectivity_lines(building, joined, storey_names, labels)
    glass = len(building.glass_walls)
    parts = sum(1 for w in building.walls if w.parent is not None)
    lines += ["", f"Walls: {len(building.walls)} ({glass} glass, {parts} curtain-wall parts); "
                  f"windows: {len(building.windows)}; columns: {len(building.columns)}"]
    if building.schedule is not None:
        lines += _schedule_lines(building.schedule)
    if building.assets:
        lines += ["", f"Assets ({len(building.assets)})"]
        for a in building.assets:
            lines.append(f"  {shown(a.id):<12} in {labels.get(a.space or '', '-'):<28} x {a.position[0]:8.3f}  "
                         f"y {a.position[1]:8.3f}  z {a.position[2]:6.2f}  ± {a.std_m[0]:.3f} / {a.std_m[1]:.3f} m")
    if building.warnings:
        lines += ["", f"Warnings ({len(building.warnings)})"]
        lines += [f"  - {shown(w, max_chars=4 * MAX_CHARS)}" for w in building.warnings]
    return "\n".join(lines)


def _schedule_lines(schedule: Schedule) -> list[str]:
    """The schedule's tasks, nested under their parents, with their planned dates and what they build."""
    lines = ["", f"Schedule {shown(schedule.name)!s} ({len(schedule.tasks)} tasks, from the "
                 + ("model" if schedule.source == "ifc" else "file beside it") + ")"]
    lines.append(_row(("Task", "Start", "Finish", "Elements"), (40, 11, 11)))
    depth: dict[str, int] = {}
    for task in schedule.tasks:
        depth[task.id] = depth.get(task.parent or "", -1) + 1 if task.parent else 0
        start, finish = schedule.span(task.id)
        built = len(schedule.elements_of(task.id))
        lines.append(_row(("  " * depth[task.id] + shown(task.label),
                           start.date().isoformat() if start else "-", finish.date().isoformat() if finish else "-",
                           str(built)), (40, 11, 11)))
    return lines


def _connection_lines(building: Building, joined: Connectivity | None, storey_names: dict[str, str],
                      labels: dict[str, str]) -> list[str]:
    """Stairs, ramps and lifts: where each opens onto each storey, and whether the robot takes it."""
    lines = ["", f"Stairs, ramps and lifts ({len(building.vertical_connections)})"]
    lines.append(_row(("Name", "Kind", "Found by", "Opens onto"), (56, 6, 10)))
    for v in building.vertical_connections:
        onto = " | ".join(f"{storey_names.get(x.storey, x.storey)}: {labels.get(x.space or '', '-')}"
                          for x in v.landings) or "-"
        lines.append(_row((shown(v.label), v.kind, v.source, onto), (56, 6, 10)))
        if joined is not None and v.id in joined.unclimbable:
            lines.append(f"    not for this robot: {shown(joined.unclimbable[v.id], max_chars=4 * MAX_CHARS)}")
    return lines


def _connectivity_lines(building: Building, joined: Connectivity, storey_names: dict[str, str],
                        labels: dict[str, str]) -> list[str]:
    by_storey: dict[str, list] = {}
    for island in joined.islands:
        by_storey.setdefault(island.storey, []).append(island)
    lines = ["", "Islands: spaces that doors and openings join, per storey"]
    for storey, islands in by_storey.items():
        sizes = ", ".join(str(len(i.spaces)) for i in islands)
        lines.append(f"  {storey_names.get(storey, storey)}: {len(islands)} ({sizes} spaces)")
        for island in islands[1:]:
            names = ", ".join(labels.get(s, s) for s in island.spaces[:3]) + (" …" if len(island.spaces) > 3 else "")
            why = "the grid keeps it apart too" if island.apart_on_grid else "the grid joins it to others: see below"
            lines.append(f"    - {names}: {why}")
    passages = {d.id: d for d in building.passages}
    for passage, reason in joined.impassable.items():
        passage_label = shown(passages[passage].label if passage in passages else passage)
        lines.append(f"  not for this robot: {passage_label}: {shown(reason, max_chars=4 * MAX_CHARS)}")
    if joined.closed_off:
        lines.append("  no free floor on the map: " + ", ".join(labels.get(s, s) for s in joined.closed_off))
    if joined.disagreements:
        lines += ["", f"Room graph and grid disagree ({len(joined.disagreements)})"]
        for d in joined.disagreements:
            via = f" at {shown(passages[d.passage].label)}" if d.passage in passages else ""
            lines.append(f"  - {labels.get(d.spaces[0], d.spaces[0])} / {labels.get(d.spaces[1], d.spaces[1])}{via}: "
                         f"{shown(d.reason, max_chars=4 * MAX_CHARS)}")
    else:
        lines.append("  the room graph and the grid agree on every pair of spaces")
    return lines


def _row(cells: tuple[str, ...], widths: tuple[int, ...]) -> str:
    padded = [_fit(cell, width) for cell, width in zip(cells, widths)]
    return "  " + " ".join(padded + list(cells[len(widths):]))


def _fit(text: str, width: int) -> str:
    return text.ljust(width) if len(text) <= width else text[: width - 1] + "…"
