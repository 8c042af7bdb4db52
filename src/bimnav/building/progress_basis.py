"""What a task's % complete is measured on: the elements a survey's 2-D lidar can say built or not built,
each weighing its length (the work of a wall grows with it), and the % of a set of them from their states.

Measured: the opaque walls and partitions and the columns, at least :data:`THIN_M` thick. Not measured:
glass (glazed walls, curtain-wall panels, windows: the lidar sees through it), doors (a leaf stands open or
shut), what is thinner (a curtain wall's mullion, a furring lining: a survey can see it built but never say it
is not) and every other kind (slabs, beams, services). :func:`percent_built` gives the % of the measured
elements of a task from those observed, and stands for the others (extrapolated from them) where some were
not observed; a truth that knows every element's state gives the same function all of them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from bimnav.building.model import Building, WallKind

THIN_M = 0.1  # an element thinner than this is seen built or not at all: it counts in no task's %
# the states a survey gives an element (bimnav.navigation.build_progress)
BUILT = "built"  # the lidar saw it where the model has it, within the tolerance
NOT_BUILT = "not_built"  # a clear view of where it should be, and nothing there
NOT_OBSERVED = "not_observed"  # no clear view of it: said so, never guessed
NOT_JUDGED = "not_judged"  # what a 2-D lidar cannot judge (glass, door leaves, what is not at its height)
STATES = (BUILT, NOT_BUILT, NOT_OBSERVED, NOT_JUDGED)
OBSERVED, EXTRAPOLATED = "observed", "extrapolated"  # a % from all its measured elements, or from some


def extent(footprint) -> tuple[float, float]:
    """The length and thickness of ``footprint``: the long and short sides of its minimum rotated rectangle."""
    coords = np.asarray(footprint.minimum_rotated_rectangle.exterior.coords)[:3]
    sides = np.hypot(*np.diff(coords, axis=0).T)
    return float(sides.max()), float(sides.min())


def measured_lengths(building: Building) -> dict[str, float]:
    """The length (m) of each element of ``building`` a task's % is measured on, by GlobalId."""
    shapes = {w.id: w.footprint for w in building.walls if not w.is_glass and w.kind != WallKind.CURTAIN_PANEL}
    shapes |= {c.id: c.footprint for c in building.columns}
    found: dict[str, float] = {}
    for element, footprint in shapes.items():
        length, thickness = extent(footprint)
        if thickness >= THIN_M and length > 0.0:
            found[element] = length
    return found


@dataclass(frozen=True)
class Measured:
    """The % complete of a set of elements (:func:`percent_built`)."""

    percent: float | None  # 0-100: the length built of those observed over their length; None: none observed
    basis: str | None  # OBSERVED: every measured element was; EXTRAPOLATED: some were not, the % stands for them
    observed_share: float | None  # 0-1, by length, of the measured elements observed; None: none measured
    measured: int  # how many of the elements count


def percent_built(elements: Iterable[str], states: Mapping[str, str], lengths: Mapping[str, float]) -> Measured:
    """The % complete of ``elements`` (a task's, with its subtasks') in ``states`` (each one's, by id),
    weighing those measured by their ``lengths`` (:func:`measured_lengths`); an element observed is one
    whose state is built or not built."""
    measured = [e for e in dict.fromkeys(elements) if lengths.get(e)]
    seen = [e for e in measured if states.get(e) in (BUILT, NOT_BUILT)]
    total, looked = sum(lengths[e] for e in measured), sum(lengths[e] for e in seen)
    built = sum(lengths[e] for e in seen if states[e] == BUILT)
    return Measured(100.0 * built / looked if seen else None,
                    None if not seen else OBSERVED if len(seen) == len(measured) else EXTRAPOLATED,
                    looked / total if measured else None, len(measured))
