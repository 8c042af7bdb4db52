"""Walk the package's syntax trees and report what is too big to read in one go.

    python scripts/sizes.py [PATH ...]     (default: src/bimnav)

Reports, one line each: a module over 400 lines, a function over 60 lines and a class that sets more
than 25 attributes on ``self``. Compiled kernels (functions decorated with numba's ``njit`` / ``jit``)
are left out, and so is the size of a module of kernels (over three quarters of its functions
compiled): they are written as flat loops on purpose. Exits 1 when anything is reported.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from pathlib import Path

MODULE_LINES = 400
FUNCTION_LINES = 60
CLASS_ATTRIBUTES = 25
COMPILERS = {"njit", "jit", "vectorize", "guvectorize"}


def _compiled(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    for decorator in node.decorator_list:
        target = decorator.func if isinstance(decorator, ast.Call) else decorator
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in COMPILERS:
            return True
    return False


def _self_attributes(cls: ast.ClassDef) -> set[str]:
    names = set()
    for node in ast.walk(cls):
        targets: list[ast.expr] = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, ast.AnnAssign | ast.AugAssign):
            targets = [node.target]
        for target in targets:
            for part in ast.walk(target):
                if (isinstance(part, ast.Attribute) and isinstance(part.value, ast.Name)
                        and part.value.id == "self"):
                    names.add(part.attr)
    return names


def problems(path: Path) -> Iterator[str]:
    """The lines to report for one module."""
    text = path.read_text(encoding="utf-8")
    lines = len(text.splitlines())
    tree = ast.parse(text, filename=str(path))
    functions = [node for node in tree.body if isinstance(node, ast.FunctionDef)]
    kernels = sum(map(_compiled, functions)) > 0.75 * len(functions) if functions else False
    if lines > MODULE_LINES and not kernels:
        yield f"{path}: {lines} lines (at most {MODULE_LINES})"
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and not _compiled(node):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            if length > FUNCTION_LINES:
                yield f"{path}:{node.lineno}: function {node.name} has {length} lines (at most {FUNCTION_LINES})"
        elif isinstance(node, ast.ClassDef):
            count = len(_self_attributes(node))
            if count > CLASS_ATTRIBUTES:
                yield f"{path}:{node.lineno}: class {node.name} sets {count} attributes (at most {CLASS_ATTRIBUTES})"


def main(argv: list[str]) -> int:
    roots = [Path(arg) for arg in argv] or [Path(__file__).resolve().parent.parent / "src" / "bimnav"]
    found = [line for root in roots
             for path in (sorted(root.rglob("*.py")) if root.is_dir() else [root])
             for line in problems(path)]
    print("\n".join(found) if found else "sizes: every module, function and class within its limits")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
