"""What :func:`bimnav.navigation.connectivity.connectivity` finds, as plain records: the room graph's
islands and where the grid disagrees. Apart from the finding (its grids, SciPy), so that a result kept
in the cache (``bimnav inspect``) is read back without importing what made it."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Island:
    """Spaces of one storey that doors and openings join, largest first; ``apart_on_grid`` when the
    grid keeps them apart from the storey's other islands too (the island is justified)."""

    storey: str
    spaces: tuple[str, ...]
    apart_on_grid: bool


@dataclass(frozen=True)
class Disagreement:
    """Two spaces the room graph and the grid see differently, the passage concerned, and why."""

    storey: str
    spaces: tuple[str, str]
    passage: str | None
    reason: str


@dataclass(frozen=True)
class Connectivity:
    islands: tuple[Island, ...]
    disagreements: tuple[Disagreement, ...]
    closed_off: tuple[str, ...]  # spaces with no free floor on the grid (a room its stair fills)
    impassable: dict[str, str]  # passage id -> why the robot cannot take it (the semantic map's reason)
    unclimbable: dict[str, str] = field(default_factory=dict)  # stair, ramp or lift id -> why the robot cannot
