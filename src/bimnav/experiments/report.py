"""What every experiment writes: ``DIR/<name>.md`` (a Markdown section with its figures beside it),
``DIR/summary.json``, and the paper's result beside ours at the end of the section; and how each figure
is given with its spread (:func:`spread`: N, a bootstrap 95 % interval of the mean, the worst case) and
set beside the paper's (:func:`headline`, the rows of the report's first table)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bimnav.experiments import paper
from bimnav.ifc import load_building
from bimnav.ifc.demo import write_demo_building

OFFICE_A = paper.section("report")["office_a"]
# the README tutorial's trip on it: a corridor on Level 1 to an office across the floor
OFFICE_A_TRIP: tuple[str, str] = tuple(paper.section("report")["office_a_trip"])


def spread(values: Sequence[float], *, worst: str = "max", resamples: int = 2000, seed: int = 0) -> dict:
    """A figure over ``n`` seeds (or operators, or room pairs) with its spread: the mean, a percentile
    bootstrap 95 % interval of the mean (``resamples`` draws with replacement, seeded), and the worst
    case (``worst`` = "max" where higher is worse, "min" where lower is). One value has no interval
    (``low`` = ``high`` = the value); none gives ``n`` = 0 and no numbers."""
    data = np.asarray([float(v) for v in values], dtype=float)
    if data.size == 0:
        return {"n": 0, "mean": None, "low": None, "high": None, "worst": None, "worst_is": worst}
    if worst not in ("max", "min"):
        raise ValueError(f"worst must be 'max' or 'min', got {worst!r}")
    rng = np.random.default_rng(seed)
    means = data[rng.integers(data.size, size=(resamples, data.size))].mean(axis=1) if data.size > 1 else data
    low, high = np.percentile(means, [2.5, 97.5])
    return {"n": int(data.size), "mean": float(data.mean()), "low": float(low), "high": float(high),
            "worst": float(data.max() if worst == "max" else data.min()), "worst_is": worst}


def show(s: dict, digits: int = 2, unit: str = "") -> str:
    """:func:`spread`'s figure as the report writes it: ``mean [low, high], worst w (N = n)``."""
    if not s["n"]:
        return "– (N = 0)"
    f = f"{{:.{digits}f}}"
    return (f"{f.format(s['mean'])}{unit} [{f.format(s['low'])}, {f.format(s['high'])}], "
            f"worst {f.format(s['worst'])}{unit} (N = {s['n']})")


def headline(figure: str, paper: str, ours: str, agrees: str) -> dict:
    """One row of the report's first table: what, the paper's number, ours with its interval, and
    whether they agree ("yes", "no: why", "partly: …", "not comparable: …")."""
    return {"figure": figure, "paper": paper, "bimnav": ours, "agrees": agrees}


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
    roots += [Path.cwd().parent / "shared", Path(__file__).resolve().parents[4] / "shared"]
    for root in roots:
        if (root / "ifc" / name).exists():
            return root / "ifc" / name
    return None


def plot_sweep(panels: list[dict], path: Path, *, ylabel: str, title: str,
               hlines: Sequence[tuple[float, str, dict]] = ()) -> None:
    """A sensitivity sweep's figure, one panel per chosen parameter, the y axis shared: each panel a dict
    with ``label`` (its x axis), ``x``, ``series`` (each ``{"label", "y"}``, with ``low`` and ``high`` for
    a band, ``style`` a matplotlib format), optionally ``default`` (the model's value, a dotted line) and
    ``title``; ``hlines``: (y, label, line keywords) drawn on every panel (a threshold, the paper's value)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels) + 0.6, 3.6), sharey=True, squeeze=False)
    for ax, panel in zip(axes[0], panels):
        for series in panel["series"]:
            if "low" in series:
                ax.fill_between(panel["x"], series["low"], series["high"], alpha=0.2)
            ax.plot(panel["x"], series["y"], series.get("style", "o-"), label=series["label"])
        for y, label, style in hlines:
            ax.axhline(y, label=label, **style)
        if panel.get("default") is not None:
            ax.axvline(panel["default"], color="0.6", ls=":", label="the model's value")
        ax.set_xlabel(panel["label"])
        if panel.get("title"):
            ax.set_title(panel["title"], fontsize=9)
    axes[0][0].set_ylabel(ylabel)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
