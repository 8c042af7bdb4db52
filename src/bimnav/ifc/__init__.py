"""The IFC adapter: the only package that imports IfcOpenShell.

Reading IFC into a :class:`bimnav.building.Building`, and authoring the demo building.
"""

from bimnav.ifc.reader import load_building
from bimnav.ifc.source import open_ifc

__all__ = ["load_building", "open_ifc"]
