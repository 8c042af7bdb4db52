"""What every experiment writes: ``DIR/<name>.md`` (a Markdown section with its figures beside it),
``DIR/summary.json``, and the paper's result beside ours at the end of the section."""

from __future__ import annotations

import json
from pathlib import Path

from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building

OFFICE_A = "Office_A_20110811.ifc"
# the README tutorial's trip on it: a corridor on Level 1 to an office across the floor
OFFICE_A_TRIP = ("121", "GEOINT")


def write_section(out_dir: Path, name: str, markdown: str, summary: dict, *, paper: str) -> dict:
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    (out_dir / f"{name}.md").write_text(markdown.rstrip() + "\n\n**The paper, beside ours.** " + paper.strip() + "\n")
    return summary


def demo_model(out_dir: Path):
    out_dir.mkdir(parents=True, exist_ok=True)
    return load_building(write_demo_building(out_dir / "demo.ifc"))


def find_model(name: str) -> Path | None:
    """A shared model (``../shared/ifc`` beside the checkout, or ``BIMNAV_SHARED``), if it is here."""
    import os

    roots = [Path(os.environ["BIMNAV_SHARED"])] if os.environ.get("BIMNAV_SHARED") else []
    roots += [Path.cwd().parent / "shared", Path(__file__).resolve().parents[5] / "shared"]
    for root in roots:
        if (root / "ifc" / name).exists():
            return root / "ifc" / name
    return None
