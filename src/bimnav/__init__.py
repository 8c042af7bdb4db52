"""bimnav: BIM-aided robot navigation and asset localization with a semantic operator interface.

>>> import bimnav
>>> building = bimnav.load_building("model.ifc")  # doctest: +SKIP
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from bimnav._version import __version__

if TYPE_CHECKING:
    from bimnav.ifc import load_building

__all__ = ["__version__", "load_building"]


def __getattr__(name: str) -> Any:
    # Importing ifcopenshell takes a while; pay for it only when an IFC file is read.
    if name == "load_building":
        from bimnav.ifc import load_building

        return load_building
    raise AttributeError(f"module 'bimnav' has no attribute {name!r}")
