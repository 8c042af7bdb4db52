"""The docs' examples are the program's: every fenced block says its language, every ``bimnav`` command
shown parses with the real parser, the README's tutorial runs, a ``console`` block's output is what the
command prints, the Python examples run and the TOML ones load."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^ *```([^\n`]*)\n(.*?)^ *```", re.S | re.M)
LANGUAGES = {"sh", "console", "python", "toml", "text", "xml", "yaml", "nginx", "json"}
SERIAL = ("bimnav.ros2",)  # examples that join a DDS domain run beside the real-time tests


def _blocks(language: str) -> list[tuple[str, str]]:
    """(where, text) of every block whose info string starts with ``language``."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in FENCE.finditer(text):
            info = match.group(1).split()
            if info and info[0] == language:
                line = text.count("\n", 0, match.start()) + 1
                found.append((f"{page.relative_to(ROOT)}:{line}" + ("".join(f" {w}" for w in info[1:])),
                              match.group(2)))
    return found


def _commands(block: str) -> list[str]:
    """The command lines of a shell block: continuations joined, comments and prompts dropped."""
    joined = re.sub(r"\\\n\s*", " ", block)
    lines = []
    for line in joined.splitlines():
        line = line.removeprefix("$ ").strip()
        if line and not line.startswith("#"):
            lines.append(line)
    return lines


def _bimnav_argv(line: str) -> list[str] | None:
    """A shell line's ``bimnav`` arguments (optional parts shown as ``[--flag]`` taken as given), or None."""
    words = shlex.split(line, comments=True)
    if not words or words[0] != "bimnav":
        return None
    argv = [word.strip("[]") for word in words[1:]]
    return [word for word in argv if word not in {"&", ""}]


def test_every_block_says_its_language():
    for page in PAGES:
        for match in FENCE.finditer(page.read_text(encoding="utf-8")):
            info = match.group(1).split()
            assert info and info[0] in LANGUAGES, f"{page.name}: a block fenced {match.group(1)!r}"


SHOWN = [(where, argv) for where, block in _blocks("sh") + _blocks("console")
         for line in _commands(block) if (argv := _bimnav_argv(line)) is not None]


def test_the_docs_show_commands():
    assert len(SHOWN) >= 10


@pytest.mark.parametrize(("where", "argv"), SHOWN, ids=[f"{w} {' '.join(a[:1])}" for w, a in SHOWN])
def test_every_shown_command_parses(where, argv):
    from bimnav.cli import build_parser

    try:
        build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse has printed why on stderr
        pytest.fail(f"{where}: `bimnav {' '.join(argv)}` does not parse (exit {exc.code})")


def _run(argv: list[str], cwd: Path, timeout_s: float = 240) -> subprocess.CompletedProcess:
    env = dict(os.environ, COLUMNS="100")
    return subprocess.run([sys.executable, "-m", "bimnav", *argv], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout_s)


@pytest.mark.slow
def test_the_readme_tutorial_runs(tmp_path):
    """The tutorial's commands that end by themselves run as shown, from a checkout beside ``../shared``
    (here a copy of the layout: the tutorial's relative paths resolve the same way)."""
    (tmp_path / "shared").symlink_to((ROOT.parent / "shared").resolve())
    work = tmp_path / "repo"
    work.mkdir()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    tutorial = readme.split("## Five-minute tutorial", 1)[1]
    block = FENCE.search(tutorial)
    assert block is not None
    ran = 0
    for line in _commands(block.group(2)):
        argv = _bimnav_argv(line)
        if argv is None or argv[0] in {"serve", "demo", "twin"}:  # servers: their start is tested elsewhere
            continue
        result = _run(argv, work)
        assert result.returncode == 0, f"`{line}`: {result.stderr}"
        ran += 1
    assert ran >= 3
    assert (work / "office-map" / "map.yaml").is_file() and (work / "office-map" / "preview.png").is_file()


def _console_examples() -> list[tuple[str, str, str]]:
    examples = []
    for where, block in _blocks("console"):
        command, _, shown = block.partition("\n")
        examples.append((where, command.removeprefix("$ "), shown))
    return examples


@pytest.mark.slow
@pytest.mark.parametrize(("where", "command", "shown"), _console_examples(),
                         ids=[w for w, _, _ in _console_examples()])
def test_a_console_example_prints_what_it_shows(where, command, shown, tmp_path):
    """The output shown is the program's (whitespace aside: pages wrap long lines); model files named
    in the command are found in ``../shared/ifc``."""
    argv = _bimnav_argv(command)
    assert argv is not None, where
    models = ROOT.parent / "shared" / "ifc"
    argv = [str(models / word) if (models / word).is_file() else word for word in argv]
    result = _run(argv, tmp_path)
    assert " ".join((result.stdout + result.stderr).split()) == " ".join(shown.split()), where


PYTHON = [pytest.param(where, code, id=where, marks=[pytest.mark.serial] if any(s in code for s in SERIAL) else [])
          for where, code in _blocks("python")]


@pytest.mark.parametrize(("where", "code"), PYTHON)
def test_a_python_example_runs_or_is_marked_a_fragment(where, code, tmp_path):
    """A block fenced ``python`` runs as shown, in a fresh interpreter; one fenced ``python fragment``
    (a shape to follow, not a program) at least compiles and its imports from bimnav resolve."""
    compile(code, where, "exec")
    if where.endswith(" fragment"):
        imports = "\n".join(line for line in code.splitlines() if re.match(r"(from bimnav\S* import|import bimnav)", line))
        code = imports
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"{where}:\n{result.stderr}"


@pytest.mark.slow
def test_the_connectors_example_declares_its_lift_on_office_a(tmp_path):
    """docs/storeys.md's site file, as shown, adds its lift between Office_A's two storeys."""
    from bimnav.building.connectors import with_connectors
    from bimnav.ifc import load_building

    (where, text), = [(w, t) for w, t in _blocks("toml") if "[[connector]]" in t]
    site_file = tmp_path / "connectors.toml"
    site_file.write_text(text, encoding="utf-8")
    building = load_building(ROOT.parent / "shared" / "ifc" / "Office_A_20110811.ifc")
    before = {c.id for c in building.vertical_connections}
    added = [c for c in with_connectors(building, site_file).vertical_connections if c.id not in before]
    assert [(c.name, c.kind) for c in added] == [("Hoist A", "lift")], where
    assert {building.storey(s).name for s in added[0].storeys} == {"Level 1", "Level 2"}
