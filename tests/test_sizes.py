"""The package stays readable: ``scripts/sizes.py`` finds no module over 400 lines, no function over 60 and
no class setting more than 25 attributes; and nine modules in ten with logic in them (over 40 lines) have a
test file named after them."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "bimnav"


def _sizes():
    spec = importlib.util.spec_from_file_location("sizes", ROOT / "scripts" / "sizes.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_no_module_function_or_class_is_over_its_limit():
    sizes = _sizes()
    found = [line for path in sorted(PACKAGE.rglob("*.py")) for line in sizes.problems(path)]
    assert found == []


def test_the_checker_finds_what_is_over_a_limit(tmp_path):
    sizes = _sizes()
    long_function = "def f():\n" + "    x = 1\n" * 61
    many = "class C:\n    def __init__(self):\n" + "".join(f"        self.a{i} = {i}\n" for i in range(26))
    kernel = "from numba import njit\n\n@njit(cache=True)\ndef k():\n" + "    x = 1\n" * 70
    for name, text in (("f.py", long_function), ("c.py", many), ("k.py", kernel), ("m.py", "x = 1\n" * 401)):
        (tmp_path / name).write_text(text)
    found = {Path(line.split(":")[0]).name for path in sorted(tmp_path.glob("*.py")) for line in sizes.problems(path)}
    assert found == {"f.py", "c.py", "m.py"}  # a compiled kernel is exempt


def test_nine_modules_in_ten_have_a_test_file_named_after_them():
    tests = {p.stem for p in (ROOT / "tests").rglob("test_*.py")}
    modules = [p for p in PACKAGE.rglob("*.py") if "vendor" not in p.parts and len(p.read_text().splitlines()) > 40]
    named = [p for p in modules
             if f"test_{(p.parent.name if p.stem == '__init__' else p.stem).lstrip('_')}" in tests]
    assert len(named) >= 0.9 * len(modules), sorted(str(p.relative_to(PACKAGE)) for p in set(modules) - set(named))
