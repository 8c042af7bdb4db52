"""``load_building``: an IFC file in, a :class:`bimnav.building.Building` out — read afresh
(:mod:`bimnav.ifc.reader`), or opened from the building cache (:mod:`bimnav.ifc.cache`) without
importing IfcOpenShell or the reader at all when the model was read before."""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

from bimnav.building.model import Building
from bimnav.ifc import cache as building_cache
from bimnav.ifc.schedule_csv import schedule_csv_path


def load_building(
    path: str | Path, *, use_space_boundaries: bool = True, progress: bool | None = None,
    derive_rooms: bool | None = None, cache: bool = True, storey: str | None = None,
) -> Building:
    """Read an IFC2X3 or IFC4 file into a :class:`Building` (metres, world coordinates).

    Door–space links come from the model's IfcRelSpaceBoundary where it has them (unless
    ``use_space_boundaries`` is False), else from geometry: both sides of the door, across its
    host wall, are probed against the space footprints of its storey. What the model lacks is
    reported in ``Building.warnings``; only an unreadable file raises (:class:`IfcFileError`).
    ``progress`` shows a progress bar on stderr for imports longer than a second and a half
    (None: only when stderr is a terminal). ``derive_rooms`` finds rooms from the walls and doors
    (:mod:`bimnav.building.derived_rooms`): None, on the storeys that have no IfcSpace (in a model
    that has some elsewhere, only those with doors: not a foundation or a roof); True, on
    every storey, in place of the model's spaces; False, never.

    ``storey`` (a storey's name or GlobalId) reads only that storey: its elements, spaces and doors, the
    building's only storey (what ``map --storey`` and ``serve --storey`` need, without reading the rest of
    a big model's geometry); a name the model lacks raises :class:`bimnav.errors.UnknownRoomError`.

    The model's construction schedule (its IfcWorkSchedule, or ``DESIGN.schedule.csv`` beside
    ``DESIGN.ifc``) is ``Building.schedule`` (:mod:`bimnav.ifc.schedule`).

    A model read before, unchanged, opens from bimnav's cache (:mod:`bimnav.ifc.cache`: the file's
    content, the options, a schedule beside it and bimnav's code decide) unless ``cache`` is False.
    """
    beside = schedule_csv_path(Path(path))  # a schedule beside the model is part of what is read
    schedule_key = hashlib.blake2b(beside.read_bytes(), digest_size=20).hexdigest() if beside.is_file() else None
    entry = building_cache.entry(Path(path), (use_space_boundaries, derive_rooms, schedule_key, storey)) if cache else None
    unreadable: list[str] = []
    if entry is not None and (kept := building_cache.load(entry, Path(path), unreadable)) is not None:
        return kept
    from bimnav.ifc.context import ReadContext  # IfcOpenShell and the reading: only for a model not kept
    from bimnav.ifc.reader import read_model
    from bimnav.ifc.source import open_ifc

    context = ReadContext(open_ifc(path), Path(path), use_space_boundaries=use_space_boundaries,
                          derive_rooms=derive_rooms, progress=progress, storey=storey)
    building, named_by_file = read_model(context)
    if entry is not None:
        building_cache.store(entry, building, named_by_file=named_by_file)
    return replace(building, warnings=(*unreadable, *building.warnings)) if unreadable else building
