"""The layers of DESIGN.md hold: an import only points down the list, and only bimnav.ifc imports IfcOpenShell."""

from __future__ import annotations

import ast
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "src" / "bimnav"
# Lower number = lower layer. Modules at the same layer may import each other.
LAYERS = {
    "bimnav._version": 0,
    "bimnav.errors": 1,
    "bimnav.geometry": 1,
    "bimnav.building": 2,
    "bimnav.ifc": 3,
    "bimnav.semantic": 4,
    "bimnav.grid": 4,
    "bimnav.localization": 4,
    "bimnav.uwb": 4,
    "bimnav.sim": 5,
    "bimnav.navigation": 6,
    "bimnav.app": 7,
}
FACADES = {"bimnav", "bimnav.__main__"}  # the package's front door may reach any layer


def layer_of(module: str) -> int | None:
    for prefix, layer in LAYERS.items():
        if module == prefix or module.startswith(prefix + "."):
            return layer
    return None


def module_name(path: Path, package_root: Path) -> str:
    parts = path.relative_to(package_root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, module: str) -> list[str]:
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
                found.append(".".join(base + ([node.module] if node.module else [])))
            elif node.module:
                found.append(node.module)
    return found


def violations(package_root: Path) -> list[str]:
    """Every import in ``package_root`` that points up the layers or into IfcOpenShell from outside bimnav.ifc."""
    problems = []
    for path in sorted(package_root.rglob("*.py")):
        module = module_name(path, package_root)
        if module in FACADES:
            continue
        own = layer_of(module)
        if own is None:
            problems.append(f"{module}: not in any layer of DESIGN.md")
            continue
        for target in imports_of(path, module):
            if target.split(".")[0] == "ifcopenshell" and not module.startswith("bimnav.ifc"):
                problems.append(f"{module} imports {target}: only bimnav.ifc may import IfcOpenShell")
            target_layer = layer_of(target)
            if target.startswith("bimnav") and target_layer is not None and target_layer > own:
                problems.append(f"{module} (layer {own}) imports {target} (layer {target_layer})")
    return problems


def test_no_import_points_up_the_layers():
    assert violations(PACKAGE) == []


def test_the_check_catches_an_upward_import(tmp_path):
    fake = tmp_path / "bimnav"
    (fake / "building").mkdir(parents=True)
    (fake / "app").mkdir()
    (fake / "__init__.py").write_text("")
    (fake / "app" / "__init__.py").write_text("")
    (fake / "building" / "__init__.py").write_text("from bimnav.app import cli\nimport ifcopenshell\n")
    (fake / "building" / "model.py").write_text("from ..app import cli\n")
    found = violations(fake)
    assert any("bimnav.building (layer 2) imports bimnav.app" in p for p in found)
    assert any("bimnav.building.model (layer 2) imports bimnav.app" in p for p in found)
    assert any("only bimnav.ifc may import IfcOpenShell" in p for p in found)
