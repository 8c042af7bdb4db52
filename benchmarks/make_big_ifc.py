"""Write a big IFC4 model from a small real one: its storeys stacked as the storeys of one building,
and that building repeated as several buildings of one site.

    python benchmarks/make_big_ifc.py OUT.ifc [--target-mb 200] [--storeys 40] [--buildings N] [--source FILE.ifc]

The source (default: the shared ``Office_A_20110811.ifc``, IFC2X3) is migrated to IFC4 with IfcOpenShell's
schema migrator, then written again and again as text, each copy with its STEP ids shifted: every copy has
its own entities (elements, GlobalIds, placements, geometry, materials, types, spaces, doors and space
boundaries); only the project, its units, contexts and owner history and the site are shared. A copy is
one storey set: copy ``k`` of building ``b`` stands ``k`` times the set's height above the first, named
``NAME [b+1.k+1]``, and building ``b`` stands ``b`` times the plan's width plus 20 m east of the first. As many
copies are written as reach ``--target-mb`` (at least one): ``--storeys`` storeys at most to a building
(rounded down to whole sets), as many buildings as it takes, unless ``--buildings`` says how many.
The same arguments write the same bytes (GlobalIds from a hash of the source's and the copy's place).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import math
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import ifcopenshell
import ifcopenshell.guid
import ifcopenshell.ifcopenshell_wrapper as wrapper
import ifcopenshell.util.unit
from ifcopenshell.util.schema import Migrator

SOURCE = Path(__file__).resolve().parents[2] / "shared" / "ifc" / "Office_A_20110811.ifc"
_LINE = re.compile(r"#(\d+)=(\w+)\((.*)\);$")
_REF = re.compile(r"#(\d+)")
_GAP_M = 20.0  # between the buildings of the site


@dataclass(frozen=True)
class Plan:
    """How many storey sets: ``stack`` to a building, ``buildings`` of them."""

    stack: int
    buildings: int


@dataclass
class _Source:
    """The migrated source as lines of text, and the entities a copy treats apart."""

    lines: dict[int, tuple[str, str]]  # id -> (TYPE, arguments)
    shared: set[int]
    building: int
    building_placement: int
    site_aggregation: int  # IfcRelAggregates of the site and the building
    storeys: set[int]
    roots: set[int]  # entities with a GlobalId
    height_m: float  # of the storey set, in the file's length unit
    width_m: float  # of the plan (x), in the file's length unit
    unit_scale: float


def migrated(source: Path) -> ifcopenshell.file:
    """The source model in IFC4 (itself when it is IFC4 already)."""
    model = ifcopenshell.open(str(source))
    if model.schema == "IFC4":
        return model
    out = ifcopenshell.file(schema="IFC4")
    migrator = Migrator()
    with contextlib.redirect_stdout(io.StringIO()):  # a line for each IFC2X3 attribute IFC4 lacks
        for entity in model:
            migrator.migrate(entity, out)
    return out


def _closure(model: ifcopenshell.file, start: list[ifcopenshell.entity_instance]) -> set[int]:
    seen: set[int] = set()
    todo = list(start)
    while todo:
        entity = todo.pop()
        if entity.id() in seen:
            continue
        seen.add(entity.id())
        todo.extend(model.traverse(entity, max_levels=1)[1:])
    return seen


def _extent(model: ifcopenshell.file, scale: float) -> tuple[float, float]:
    """The storey set's height and the plan's width (x), in file units, from the storeys and the points."""
    elevations = sorted(float(s.Elevation or 0.0) for s in model.by_type("IfcBuildingStorey"))
    step = (elevations[-1] - elevations[0]) / max(len(elevations) - 1, 1) if len(elevations) > 1 else 3.0 / scale
    xs = [p.Coordinates[0] for p in model.by_type("IfcCartesianPoint") if len(p.Coordinates) == 3]
    width = (max(xs) - min(xs)) if xs else 50.0 / scale
    return elevations[-1] - elevations[0] + step, width


def read_source(source: Path) -> _Source:
    """The source migrated to IFC4, as text lines, with what a copy changes found."""
    model = migrated(source)
    buildings = model.by_type("IfcBuilding")
    if len(buildings) != 1 or not model.by_type("IfcBuildingStorey"):
        raise SystemExit(f"{source}: needs one IfcBuilding with storeys, has {len(buildings)} buildings")
    building = buildings[0]
    site_aggregation = [r for r in building.Decomposes if r.RelatingObject.is_a("IfcSite")]
    if not site_aggregation or building.ObjectPlacement is None:
        raise SystemExit(f"{source}: its building is on no site, or has no placement")
    shared = _closure(model, [*model.by_type("IfcProject"), *model.by_type("IfcOwnerHistory"),
                              *model.by_type("IfcSite"),
                              *(r for r in model.by_type("IfcRelAggregates") if r.RelatingObject.is_a("IfcProject"))])
    schema = wrapper.schema_by_name("IFC4")
    lines = {}
    for text in model.to_string().splitlines():
        match = _LINE.match(text)
        if match:
            lines[int(match.group(1))] = (match.group(2), match.group(3))
    kinds = {kind for kind, _ in lines.values()}
    rooted = {kind for kind in kinds if _is_root(schema.declaration_by_name(kind))}
    roots = {i for i, (kind, _) in lines.items() if kind in rooted}
    scale = float(ifcopenshell.util.unit.calculate_unit_scale(model))
    height, width = _extent(model, scale)
    return _Source(lines, shared, building.id(), building.ObjectPlacement.id(), site_aggregation[0].id(),
                   {s.id() for s in model.by_type("IfcBuildingStorey")}, roots, height, width, scale)


def _is_root(declaration: wrapper.declaration) -> bool:
    while declaration is not None:
        if declaration.name() == "IfcRoot":
            return True
        declaration = declaration.supertype()
    return False


def plan(source_bytes: int, storeys_in_source: int, *, target_mb: float, storeys: int, buildings: int | None) -> Plan:
    """The copies that make about ``target_mb`` (MB of 10^6 bytes)."""
    copies = max(1, math.ceil(target_mb * 1e6 / source_bytes))
    stack = max(1, min(copies, storeys // storeys_in_source))
    return Plan(stack, buildings if buildings is not None else math.ceil(copies / stack))


def _guid(original: str, building: int, level: int) -> str:
    if building == 0 and level == 0:
        return original
    digest = hashlib.md5(f"{original}/{building}/{level}".encode()).hexdigest()
    return str(ifcopenshell.guid.compress(digest))


def _split_args(args: str) -> list[str]:
    """Top-level arguments of an entity (strings may hold commas and brackets)."""
    out, depth, start, quoted = [], 0, 0, False
    for i, ch in enumerate(args):
        if ch == "'":
            quoted = not quoted
        elif quoted:
            continue
        elif ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(args[start:i])
            start = i + 1
    out.append(args[start:])
    return out


class _Writer:
    """Streams the copies of a source into a file, with the placements a copy moves added at the end."""

    def __init__(self, source: _Source, the_plan: Plan) -> None:
        self.src = source
        self.plan = the_plan
        self.stride = max(source.lines) + 1
        self.extra_id = self.stride * (the_plan.stack * the_plan.buildings + 1)
        self.extra: list[str] = []
        top = {source.building_placement, *source.shared}
        self.placements = {}  # id of a local placement a copy moves -> how: "building", "storey", "site"
        for i, (kind, args) in source.lines.items():
            if kind != "IFCLOCALPLACEMENT" or i in source.shared:
                continue
            rel_to = _split_args(args)[0]
            if i == source.building_placement:
                self.placements[i] = "building"
            elif rel_to == "$" or int(rel_to[1:]) in top:
                self.placements[i] = "storey" if rel_to == f"#{source.building_placement}" else "site"

    def _new(self, kind: str, args: str) -> int:
        self.extra_id += 1
        self.extra.append(f"#{self.extra_id}={kind}({args});")
        return self.extra_id

    def _ref(self, ident: int, offset: int, first: int) -> str:
        if ident in self.src.shared:
            return f"#{ident}"
        if ident in (self.src.building, self.src.building_placement):
            return f"#{ident + first}"  # every storey set of a building belongs to its one building
        return f"#{ident + offset}"

    def _moved(self, args: list[str], offset: int, first: int, dx: float, dz: float) -> list[str]:
        kind, axis = self.src.lines[int(args[1][1:])]
        if kind != "IFCAXIS2PLACEMENT3D":
            raise SystemExit(f"a top-level placement is {kind}, not IfcAxis2Placement3D: cannot move it")
        parts = _split_args(axis)
        coordinates = self.src.lines[int(parts[0][1:])][1].strip("()").split(",")
        x, y, z = ([float(c) for c in coordinates] + [0.0, 0.0, 0.0])[:3]
        point = self._new("IFCCARTESIANPOINT", f"({x + dx!r},{y!r},{z + dz!r})")
        refs = [_REF.sub(lambda m: self._ref(int(m.group(1)), offset, first), p) for p in parts[1:]]
        placed = self._new("IFCAXIS2PLACEMENT3D", ",".join([f"#{point}", *refs]))
        return [_REF.sub(lambda m: self._ref(int(m.group(1)), offset, first), args[0]), f"#{placed}"]

    def copy(self, building: int, level: int) -> Iterator[str]:
        """The lines of storey set ``level`` of building ``building``."""
        index = building * self.plan.stack + level
        offset, first = index * self.stride, building * self.plan.stack * self.stride
        dx, dz = building * (self.src.width_m + _GAP_M / self.src.unit_scale), level * self.src.height_m
        for i, (kind, args) in self.src.lines.items():
            if i in self.src.shared:
                continue
            if level > 0 and i in (self.src.building, self.src.building_placement, self.src.site_aggregation):
                continue
            how = self.placements.get(i)
            if how is not None:
                move = {"building": (dx, 0.0), "storey": (0.0, dz), "site": (dx, dz)}[how]
                yield f"#{i + offset}={kind}({','.join(self._moved(_split_args(args), offset, first, *move))});"
                continue
            if i in self.src.roots or i in self.src.storeys:
                parts = _split_args(args)
                if i in self.src.roots:
                    parts[0] = f"'{_guid(parts[0][1:-1], building, level)}'"
                if i in self.src.storeys:
                    if parts[2] != "$" and index > 0:
                        parts[2] = f"{parts[2][:-1]} [{building + 1}.{level + 1}]'"
                    parts[-1] = repr(float(parts[-1]) + dz) if parts[-1] != "$" else parts[-1]
                args = ",".join(parts)
            yield f"#{i + offset}={kind}({_REF.sub(lambda m: self._ref(int(m.group(1)), offset, first), args)});"


def write(out: Path, source: _Source, the_plan: Plan) -> None:
    """Write the planned copies of ``source`` to ``out``, streamed (one copy's text at a time)."""
    writer = _Writer(source, the_plan)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", encoding="ascii", newline="\n") as f:
        f.write("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('ViewDefinition [ReferenceView]'),'2;1');\n"
                f"FILE_NAME('{out.name}','2026-01-01T00:00:00',(''),(''),'bimnav make_big_ifc','IfcOpenShell','');\n"
                "FILE_SCHEMA(('IFC4'));\nENDSEC;\nDATA;\n")
        f.writelines(f"#{i}={kind}({args});\n" for i, (kind, args) in source.lines.items() if i in source.shared)
        for building in range(the_plan.buildings):
            for level in range(the_plan.stack):
                f.writelines(line + "\n" for line in writer.copy(building, level))
        f.writelines(line + "\n" for line in writer.extra)
        f.write("ENDSEC;\nEND-ISO-10303-21;\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, metavar="OUT.ifc")
    parser.add_argument("--target-mb", type=float, default=200.0, help="about how big (MB), default 200")
    parser.add_argument("--storeys", type=int, default=40, help="storeys to a building at most, default 40")
    parser.add_argument("--buildings", type=int, default=None, help="how many buildings (default: as the size needs)")
    parser.add_argument("--source", type=Path, default=SOURCE, help="the model repeated (default Office_A)")
    args = parser.parse_args(argv)
    if args.target_mb <= 0 or args.storeys < 1 or (args.buildings is not None and args.buildings < 1):
        parser.error("--target-mb, --storeys and --buildings must be positive")
    if not args.source.is_file():
        parser.error(f"no such source model: {args.source}")
    source = read_source(args.source)
    source_bytes = sum(len(k) + len(a) + 12 for i, (k, a) in source.lines.items() if i not in source.shared)
    the_plan = plan(source_bytes, len(source.storeys), target_mb=args.target_mb, storeys=args.storeys,
                    buildings=args.buildings)
    write(args.out, source, the_plan)
    print(f"{args.out}: {args.out.stat().st_size / 1e6:.1f} MB, {the_plan.buildings} buildings of "
          f"{the_plan.stack * len(source.storeys)} storeys ({the_plan.stack} copies of {args.source.name}'s "
          f"{len(source.storeys)})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
