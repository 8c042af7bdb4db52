"""bimnav.rosmsg stands without a middleware: importing all of it, in a fresh interpreter, loads neither
Cyclone DDS nor MCAP, Foxglove or a WebSocket library, and none of its modules names one."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "src" / "bimnav" / "rosmsg"
MIDDLEWARE = {"cyclonedds", "mcap", "mcap_ros2", "foxglove", "websockets", "rosbags"}


def test_importing_the_package_loads_no_middleware():
    modules = sorted(f"bimnav.rosmsg.{p.stem}" for p in PACKAGE.glob("*.py") if p.stem != "__init__")
    code = ("import importlib, json, sys\n"
            f"for name in {modules!r}: importlib.import_module(name)\n"
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = set(json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                           check=True, env={"PYTHONPATH": str(ROOT / "src")}).stdout))
    assert "bimnav" in loaded and "numpy" in loaded
    assert not loaded & MIDDLEWARE


def test_no_module_of_the_package_imports_a_middleware():
    for path in PACKAGE.glob("*.py"):
        for node in ast.walk(ast.parse(Path(path).read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not {n.split(".")[0] for n in names} & MIDDLEWARE, path.name
