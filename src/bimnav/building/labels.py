"""Labels that tell rooms and doors apart: what a person reads in the destination list and in errors.

On real files names collide: every space of one held-out model has the LongName ``oldSpaceGuids_``
(a tool's artefact), two kitchens share one, a door has no Name. The building decides each room's
and door's label once, over all of them (:class:`bimnav.building.Building`).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bimnav.building.model import Door, Space, Storey

# A LongName held by at least this share of a building's spaces (three or more) names no room:
# it is an exporting tool's artefact (58 of 58 spaces called "oldSpaceGuids_"), not a room type.
ARTEFACT_SHARE = 0.9
JOIN = " · "


def space_labels(spaces: Sequence[Space], storeys: Sequence[Storey] = ()) -> list[str]:
    """A label for each of ``spaces``, no two alike (ignoring case), that tells a person which room it is.

    The LongName when no other space has it; the Name and the LongName when several share the
    LongName (``"12 · Office"``); the Name alone when the LongName is empty or held by nearly
    every space (a tool's artefact such as ``oldSpaceGuids_``, see :data:`ARTEFACT_SHARE`).
    Labels that still read alike get the Name, then their storey's name, then their GlobalId:

    >>> from shapely.geometry import box
    >>> from bimnav.building import Space
    >>> rooms = [Space("a", "11", "Office", None, box(0, 0, 1, 1)), Space("b", "12", "Office", None, box(1, 0, 2, 1)),
    ...          Space("c", "13", "Kitchen", None, box(2, 0, 3, 1))]
    >>> space_labels(rooms)
    ['11 · Office', '12 · Office', 'Kitchen']
    """
    held_by = Counter(fold(s.long_name) for s in spaces)
    storey_names = {storey.id: storey.name for storey in storeys}

    def first(space: Space) -> str:
        long_name, name = space.long_name.strip(), space.name.strip()
        sharing = held_by[fold(long_name)]
        if not long_name or (len(spaces) >= 3 and sharing >= ARTEFACT_SHARE * len(spaces)):
            return name or space.id
        return _with_name(space, long_name) if sharing > 1 else long_name

    def with_storey(space: Space, label: str) -> str:
        storey = storey_names.get(space.storey or "", "").strip()
        return f"{label} ({storey})" if storey else label

    return _told_apart(spaces, [first(s) for s in spaces], (_with_name, with_storey, _with_id))


def door_labels(doors: Sequence[Door], room_labels: Mapping[str, str]) -> list[str]:
    """A label for each of ``doors``, no two alike (ignoring case): its Name (else Tag) and the rooms it joins.

    ``room_labels`` maps space GlobalIds to the rooms' labels. Doors that still read alike
    (two leaves between the same rooms, both called "Door") get their GlobalId:

    >>> from bimnav.building import Door, LinkSource
    >>> door = Door("d1", "D01", None, (0, 0), 0.9, 2.1, (0, 1), "SINGLE_SWING_LEFT", ("a", "b"), LinkSource.GEOMETRY)
    >>> door_labels([door], {"a": "Hall", "b": "Kitchen"})
    ['D01: Hall ↔ Kitchen']
    """
    def first(door: Door) -> str:
        rooms = " ↔ ".join(room_labels.get(s, s) for s in door.spaces)
        own = door.name.strip() or door.tag.strip() or "door"
        return f"{own}: {rooms}" if rooms else own

    return _told_apart(doors, [first(d) for d in doors], (_with_id,))


def _told_apart(things: Sequence, labels: list[str], refinements: Sequence[Callable[[Any, str], str]]) -> list[str]:
    """``labels``, where each refinement in turn rewrites the labels that still read alike."""
    labels = list(labels)
    for refine in refinements:
        counts = Counter(map(fold, labels))
        alike = [i for i, label in enumerate(labels) if counts[fold(label)] > 1]
        if not alike:
            break
        for i in alike:
            labels[i] = refine(things[i], labels[i])
    return labels


def _with_name(space: Space, label: str) -> str:
    name = space.name.strip()
    return f"{name}{JOIN}{label}" if name and label == space.long_name.strip() and fold(name) != fold(label) else label


def _with_id(thing: Space | Door, label: str) -> str:
    return f"{label} [{thing.id}]"


def fold(text: str) -> str:
    """A name as a lookup compares it: case and runs of spaces ignored."""
    return " ".join(text.split()).casefold()
