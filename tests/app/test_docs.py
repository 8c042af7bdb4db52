"""The documentation cannot drift: the CLI reference is the parser's own help, and the pages the
README links to exist."""

from __future__ import annotations

import re
from pathlib import Path

from bimnav.app.cli import cli_reference

ROOT = Path(__file__).resolve().parents[2]


def test_the_cli_reference_is_the_parsers_help():
    assert (ROOT / "docs" / "cli.md").read_text() == cli_reference(), "run: bash scripts/cli_docs.sh"


def test_every_command_is_in_the_reference():
    text = (ROOT / "docs" / "cli.md").read_text()
    for command in ("demo", "serve", "inspect", "plan", "map", "simulate", "locate-assets", "uwb-calibrate",
                    "experiment", "study analyze", "demo-building"):
        assert f"## bimnav {command}\n" in text


def test_the_readme_links_only_to_files_that_exist():
    readme = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(((?:docs|benchmarks|scripts)/[^)#]+)\)", readme)
    assert links, "the README links to its docs"
    for link in links:
        assert (ROOT / link).exists(), link
