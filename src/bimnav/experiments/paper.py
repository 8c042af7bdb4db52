"""The paper's numbers and the setting of its experiments, read from ``paper.toml`` beside this module
(shipped in the package): what each experiment sets its results beside, and the rooms, beacons and
tours it drives.

    >>> section("uwb")["table_1"]
    {'mean_error_x_m': 0.119, 'mean_error_y_m': 0.115}
"""

from __future__ import annotations

import functools
import tomllib
from importlib import resources
from typing import Any

SECTIONS = ("report", "uwb", "glass", "hazard", "coverage", "study", "missions", "as_built", "survey_changes",
            "build_progress")


@functools.cache
def _paper() -> dict[str, Any]:
    text = resources.files(__package__).joinpath("paper.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def section(name: str) -> dict[str, Any]:
    """The table ``[name]`` of ``paper.toml`` (one of :data:`SECTIONS`); a copy, so that a caller's
    change reaches no other."""
    if name not in SECTIONS:
        raise KeyError(f"no section {name!r} in paper.toml; there are {', '.join(SECTIONS)}")
    return _copy(_paper()[name])


def _copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value
