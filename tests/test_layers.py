"""The layers of docs/architecture.md hold.

An import only points down the list; two packages of one layer depend on each other one way only; the
package facade (``import bimnav``) is used by the app layer alone; and each wrapped third-party library is
imported by its one adapter package (IfcOpenShell by bimnav.ifc, Cyclone DDS by bimnav.ros2).
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "src" / "bimnav"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def architecture_layers() -> dict[str, int]:
    """``{package: layer}`` from the layer table of docs/architecture.md (lower number = lower layer;
    packages of one layer may import each other one way)."""
    rows = re.findall(r"^\| (\d+) \| ([^|]+) \|", ARCHITECTURE.read_text(encoding="utf-8"), re.MULTILINE)
    return {package: int(layer) for layer, packages in rows for package in re.findall(r"`(bimnav[\w.]*)`", packages)}


LAYERS = architecture_layers()
FACADE = "bimnav"
# the package's front doors may reach any layer: the facade and ``python -m bimnav``
FACADES = {FACADE, "bimnav.__main__"}
APP = "bimnav.app"  # the only layer that may use the facade, which imports the app-level API
ADAPTERS = {"ifcopenshell": "bimnav.ifc", "cyclonedds": "bimnav.ros2"}  # library -> its only importer


def layer_of(module: str) -> int | None:
    return LAYERS.get(package_of(module))


def package_of(module: str) -> str:
    """The layer entry ``module`` belongs to (``bimnav.grid.astar`` -> ``bimnav.grid``)."""
    return ".".join(module.split(".")[:2])


def within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def module_name(path: Path, package_root: Path) -> str:
    parts = path.relative_to(package_root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(name: str, package_root: Path) -> bool:
    relative = Path(*name.split(".")[1:]) if "." in name else Path()
    where = package_root / relative
    return where.with_suffix(".py").is_file() or (where / "__init__.py").is_file()


def imports_of(path: Path, module: str, package_root: Path) -> list[str]:
    """The modules ``path`` imports; ``from P import n`` counts as ``P.n`` where that is a module of ours."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative import: resolve against this module's package
                base = module.split(".")
                if not path.name == "__init__.py":
                    base = base[:-1]
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            elif node.module:
                source = node.module
            else:
                continue
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                ours = within(source, FACADE) and is_module(submodule, package_root)
                found.append(submodule if ours else source)
    return found


def import_graph(package_root: Path) -> dict[str, list[str]]:
    """Every module under ``package_root`` (facades left out) -> what it imports."""
    graph = {}
    for path in sorted(package_root.rglob("*.py")):
        module = module_name(path, package_root)
        if module not in FACADES:
            graph[module] = imports_of(path, module, package_root)
    return graph


def same_layer_imports(package_root: Path) -> dict[tuple[str, str], list[str]]:
    """``(package, other package of its layer) -> ["module imports target", ...]``."""
    edges = defaultdict(list)
    for module, targets in import_graph(package_root).items():
        for target in targets:
            own, other = package_of(module), package_of(target)
            if own != other and within(target, FACADE) and other in LAYERS and LAYERS[own] == LAYERS[other]:
                edges[own, other].append(f"{module} imports {target}")
    return dict(edges)


def same_layer_cycles(package_root: Path) -> list[str]:
    """Packages of one layer that depend on each other, directly or through others of that layer."""
    edges = same_layer_imports(package_root)
    reaches = defaultdict(set)
    for own, other in edges:
        reaches[own].add(other)
    changed = True
    while changed:  # transitive closure; a layer holds a handful of packages
        changed = False
        for package in list(reaches):
            more = set().union(*(reaches[p] for p in reaches[package])) - reaches[package]
            if more:
                reaches[package] |= more
                changed = True
    problems = []
    for (own, other), evidence in sorted(edges.items()):
        if own in reaches[other]:
            problems.append(
                f"{own} and {other} (layer {LAYERS[own]}) depend on each other: {evidence[0]}, "
                f"and {other} reaches back to {own}"
            )
    return problems


def violations(package_root: Path) -> list[str]:
    """Every import in ``package_root`` that breaks a rule of DESIGN.md's layers (see the module docstring)."""
    problems = []
    for module, targets in import_graph(package_root).items():
        own = layer_of(module)
        if own is None:
            problems.append(f"{module}: not in any layer of DESIGN.md")
            continue
        for target in targets:
            library = target.split(".")[0]
            if library in ADAPTERS and not within(module, ADAPTERS[library]):
                problems.append(f"{module} imports {target}: only {ADAPTERS[library]} may import {library}")
            if target == FACADE and not within(module, APP):
                problems.append(f"{module} imports the package facade {FACADE}: only {APP} may use it")
            target_layer = layer_of(target)
            if within(target, FACADE) and target_layer is not None and target_layer > own:
                problems.append(f"{module} (layer {own}) imports {target} (layer {target_layer})")
    return problems + same_layer_cycles(package_root)


def fake_package(root: Path, files: dict[str, str]) -> Path:
    """A package ``bimnav`` under ``root`` with the given ``{relative path: source}`` and all ``__init__``s."""
    package = root / "bimnav"
    for relative, source in files.items():
        path = package / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        for folder in [path.parent, *path.parent.parents]:
            if folder == root:
                break
            (folder / "__init__.py").touch()
        path.write_text(source)
    return package


def test_no_import_breaks_the_layers():
    assert violations(PACKAGE) == []


def test_the_check_catches_an_upward_import(tmp_path):
    fake = fake_package(
        tmp_path,
        {
            "app/__init__.py": "",
            "building/__init__.py": "from bimnav.app import cli\nimport ifcopenshell\n",
            "building/model.py": "from ..app import cli\n",
        },
    )
    found = violations(fake)
    assert any("bimnav.building (layer 2) imports bimnav.app" in p for p in found)
    assert any("bimnav.building.model (layer 2) imports bimnav.app" in p for p in found)
    assert any("only bimnav.ifc may import ifcopenshell" in p for p in found)


def test_the_check_catches_the_facade_used_below_the_app_layer(tmp_path):
    fake = fake_package(
        tmp_path,
        {
            "semantic/sbt.py": "from bimnav import load_building\n",
            "grid/astar.py": "import bimnav\n",
            "ros2/robot_backend.py": "from bimnav import __version__\n",
            "navigation/mission.py": "from bimnav import semantic\nfrom bimnav import _version\n",
            "_version.py": "",
            "app/cli.py": "import bimnav\nfrom bimnav import load_building\n",
        },
    )
    found = violations(fake)
    assert sorted(p.split(" ")[0] for p in found if "package facade" in p) == [
        "bimnav.grid.astar",
        "bimnav.ros2.robot_backend",
        "bimnav.semantic.sbt",
    ]


def test_the_check_catches_two_packages_of_one_layer_importing_each_other(tmp_path):
    fake = fake_package(
        tmp_path,
        {
            "semantic/planner.py": "from bimnav.grid.astar import astar\n",
            "grid/astar.py": "from bimnav.semantic import sbt\n",
            "semantic/sbt.py": "",
            "uwb/windows.py": "from bimnav.grid import astar\n",  # one way: allowed
        },
    )
    found = violations(fake)
    assert len(found) == 2
    assert "bimnav.grid and bimnav.semantic (layer 4) depend on each other" in found[0]
    assert "bimnav.semantic and bimnav.grid (layer 4) depend on each other" in found[1]
    assert same_layer_imports(fake)["bimnav.uwb", "bimnav.grid"] == ["bimnav.uwb.windows imports bimnav.grid.astar"]


def test_the_check_catches_a_same_layer_cycle_through_a_third_package(tmp_path):
    fake = fake_package(
        tmp_path,
        {
            "semantic/a.py": "import bimnav.grid.b\n",
            "grid/b.py": "import bimnav.uwb.c\n",
            "uwb/c.py": "from ..semantic import a\n",
        },
    )
    assert len([p for p in violations(fake) if "depend on each other" in p]) == 3


def test_the_check_places_ros2_between_navigation_and_app_and_gives_it_cyclonedds(tmp_path):
    fake = fake_package(
        tmp_path,
        {
            "ros2/robot_backend.py": "import cyclonedds.domain\nfrom bimnav.navigation import robot_interface\n",
            "ros2/wire.py": "from bimnav.app import cli\n",
            "navigation/robot_interface.py": "from bimnav.ros2 import robot_backend\n",
            "sim/world.py": "from cyclonedds.pub import DataWriter\n",
            "app/cli.py": "from bimnav.ros2.robot_backend import Ros2Robot\n",
        },
    )
    found = violations(fake)
    assert sorted(found) == [
        "bimnav.navigation.robot_interface (layer 6) imports bimnav.ros2.robot_backend (layer 7)",
        "bimnav.ros2.wire (layer 7) imports bimnav.app.cli (layer 8)",
        "bimnav.sim.world imports cyclonedds.pub: only bimnav.ros2 may import cyclonedds",
    ]


def test_the_architecture_table_names_every_package_of_bimnav():
    found = {f"bimnav.{p.stem if p.is_file() else p.name}" for p in PACKAGE.iterdir()
             if (p.suffix == ".py" and p.stem not in ("__init__", "__main__")) or (p / "__init__.py").is_file()}
    assert found == set(LAYERS)
