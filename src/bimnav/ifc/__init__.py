"""The IFC adapter: the only package that imports IfcOpenShell.

Reading IFC into a :class:`bimnav.building.Building`, and authoring the demo building. A model read
before opens from the building cache without importing IfcOpenShell (:func:`open_ifc` imports it when
first used).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bimnav.ifc.load import load_building

if TYPE_CHECKING:
    from bimnav.ifc.source import open_ifc

__all__ = ["load_building", "open_ifc"]


def __getattr__(name: str):
    if name == "open_ifc":
        from bimnav.ifc.source import open_ifc

        return open_ifc
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
