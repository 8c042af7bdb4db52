"""The locks in requirements/: what they pin, what an environment holds beside them, what moved.

    python scripts/lock.py prune LOCK            uninstall from this Python's environment every package
                                                 LOCK does not pin (bimnav itself excepted): scripts/setup.sh
                                                 runs it after installing LOCK, so the environment is LOCK
    python scripts/lock.py moved OLD NEW         print each package whose pinned version differs, one a line
    python scripts/lock.py compile OUT_DIR       write OUT_DIR/runtime.txt and OUT_DIR/test.txt from the ranges in
                                                 pyproject.toml with uv (scripts/update_lock.sh passes its uv)

The locks are pip requirement files with hashes (``uv pip compile --generate-hashes``), for Python 3.11 on
Linux x86-64: ``test.txt`` for the test extra, ``runtime.txt`` for the package alone, resolved within
``test.txt`` so that the two never pin a package differently. Both pin the set-up's own tools too: pip and
the build backend of ``[build-system]``, with which the editable install is made without build isolation.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLATFORM = ["--python-version", "3.11", "--python-platform", "x86_64-manylinux_2_36"]  # Debian 12's glibc
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)", re.MULTILINE)


def canonical(name: str) -> str:
    """A distribution's name as PEP 503 compares names."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(text: str) -> dict[str, str]:
    """``{name: version}`` of every ``name==version`` line of a lock or of ``pip freeze``."""
    return {canonical(name): version for name, version in _PIN.findall(text)}


def installed() -> dict[str, str]:
    """What this Python's environment holds, as ``pip freeze --all`` says, editable installs left out."""
    freeze = subprocess.run([sys.executable, "-m", "pip", "freeze", "--all", "--exclude-editable"],
                            check=True, capture_output=True, text=True).stdout
    return pins(freeze)


def prune(lock: Path) -> list[str]:
    """Uninstall what ``lock`` does not pin; returns the names removed."""
    extra = sorted(set(installed()) - set(pins(lock.read_text())) - {"bimnav"})
    if extra:
        subprocess.run([sys.executable, "-m", "pip", "uninstall", "-q", "-y", *extra], check=True)
    return extra


def moved(old: dict[str, str], new: dict[str, str]) -> list[str]:
    """One line per package added, removed or at another version, by name."""
    lines = []
    for name in sorted(set(old) | set(new)):
        before, after = old.get(name), new.get(name)
        if before != after:
            lines.append(f"{name}: {before or '(none)'} -> {after or '(none)'}")
    return lines


def compile_locks(out_dir: Path, uv: str = "uv") -> None:
    """Resolve the ranges of pyproject.toml afresh into ``out_dir``'s two locks."""
    build_system = tomllib.loads((ROOT / "pyproject.toml").read_text())["build-system"]["requires"]
    with tempfile.TemporaryDirectory() as tmp:
        tools = Path(tmp, "tools.in")
        tools.write_text("\n".join([*build_system, "pip"]) + "\n")
        base = [uv, "pip", "compile", "--quiet", "--generate-hashes", "--no-header", *PLATFORM,
                "pyproject.toml", str(tools)]
        env = os.environ | {"UV_CUSTOM_COMPILE_COMMAND": "bash scripts/update_lock.sh"}
        test, runtime = out_dir / "test.txt", out_dir / "runtime.txt"
        subprocess.run([*base, "--extra", "test", "-o", str(test)], check=True, cwd=ROOT, env=env)
        subprocess.run([*base, "--constraint", str(test), "-o", str(runtime)], check=True, cwd=ROOT, env=env)
    for lock, what in ((test, "the test extra"), (runtime, "bimnav alone")):
        body = lock.read_text().replace(f"-r {tools}", "the set-up's tools (pip, [build-system])")
        body = body.replace(str(test), "requirements/test.txt")
        lock.write_text(f"# The lock of {what}, for Python 3.11 on Linux x86-64: written by scripts/update_lock.sh,\n"
                        f"# installed by scripts/setup.sh. Do not edit by hand.\n{body}")


def main(argv: list[str]) -> int:
    match argv:
        case ["prune", lock]:
            for name in prune(Path(lock)):
                print(f"removed {name} (not in {lock})")
        case ["moved", old, new]:
            print("\n".join(moved(pins(Path(old).read_text()), pins(Path(new).read_text()))) or "nothing moved")
        case ["compile", out_dir, *uv]:
            compile_locks(Path(out_dir), *uv)
        case _:
            print(__doc__, file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
