"""The documentation cannot drift: the CLI reference is the parser's own help, the files every page
links to exist, and the pages speak of the product, not of how it was made."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bimnav.cli import cli_reference

ROOT = Path(__file__).resolve().parents[2]


def test_the_cli_reference_is_the_parsers_help():
    assert (ROOT / "docs" / "cli.md").read_text() == cli_reference(), "run: bash scripts/cli_docs.sh"


def test_every_command_is_in_the_reference():
    text = (ROOT / "docs" / "cli.md").read_text()
    for command in ("demo", "serve", "inspect", "plan", "map", "simulate", "locate-assets", "uwb-calibrate",
                    "experiment", "study analyze", "demo-building"):
        assert f"## bimnav {command}\n" in text


PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "benchmarks" / "README.md", *(ROOT / "docs").glob("*.md")]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_page_links_only_to_files_that_exist(page):
    links = [link for link in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8"))
             if "://" not in link]
    for link in links:
        assert (page.parent / link).exists(), link


def test_the_readme_is_an_overview_that_links_its_docs():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 150
    assert {"docs/architecture.md", "docs/features.md", "docs/cli.md", "CHANGELOG.md"} <= set(
        re.findall(r"\]\(([^)#]+)\)", readme))


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_page_speaks_of_the_development_process(page):
    text = page.read_text(encoding="utf-8")
    found = re.findall(r"session (?:of|note)|\b(?:twelfth|fourteenth|fifteenth)\b|\bhelpers?\b|issue #", text, re.I)
    assert found == []
