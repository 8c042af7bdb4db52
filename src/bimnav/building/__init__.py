"""The building domain model: what bimnav knows of a building, independent of IFC.

Frozen dataclasses in SI units (metres, radians), keyed by IFC GlobalId, with names kept as
separate fields. A :class:`Building` is produced by :func:`bimnav.load_building` and read by
every algorithm; nothing in this package knows how it was read.
"""

from bimnav.building.materials import is_glass_material, material_class
from bimnav.building.model import (
    Asset,
    Building,
    Column,
    Door,
    Landing,
    LinkSource,
    Space,
    Storey,
    VerticalConnection,
    Wall,
    WallKind,
    Window,
)
from bimnav.building.schedule import Schedule, Task

__all__ = [
    "Asset", "Building", "Column", "Door", "Landing", "LinkSource", "Schedule", "Space", "Storey", "Task",
    "VerticalConnection", "Wall", "WallKind", "Window", "is_glass_material", "material_class",
]
