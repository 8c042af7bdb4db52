"""The bimnav error hierarchy.

Every error a user can cause (a bad file, an unknown room, a malformed request) is a
:class:`BimnavError`; the CLI prints its message as one line and exits with status 2,
the HTTP API answers it with a 4xx status. Anything else is a bug and may show a traceback.
"""

from __future__ import annotations


class BimnavError(Exception):
    """Base class of every error bimnav raises on purpose."""


class MissingExtraError(BimnavError):
    """An optional package that a command needs is not installed; the message names the extra to install."""

    def __init__(self, feature: str, package: str, extra: str) -> None:
        super().__init__(feature, package, extra)  # its args: it pickles, and unpickles, as made
        self.extra = extra

    def __str__(self) -> str:
        feature, package, extra = self.args
        return f"{feature} needs {package}: pip install 'bimnav[{extra}]'"


class IfcFileError(BimnavError):
    """An IFC file cannot be read: missing, not IFC, truncated or corrupted."""


class UnsupportedSchemaError(IfcFileError):
    """The file is IFC, but of a schema bimnav (or IfcOpenShell) cannot read."""


class UnknownRoomError(BimnavError, KeyError):
    """A room named by the user matches no space of the building (or several)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownDoorError(UnknownRoomError):
    """A door named by the user matches no door of the building."""


class UnknownRobotError(UnknownRoomError):
    """A robot named by the user is none of the server's fleet."""


class UnknownElementError(UnknownRoomError):
    """A GlobalId that names no element of the model."""


class NoRouteError(BimnavError):
    """No route joins two rooms; the message says what cuts them apart."""


class BusyError(BimnavError):
    """The robot is busy (a mission or a survey is under way): what was asked waits for it to end or be stopped."""


class GridError(BimnavError):
    """A grid query that cannot be answered: a point outside the grid, or on an obstacle."""


class NoPathError(GridError):
    """No free path joins two cells of a grid."""


class WeightError(BimnavError):
    """A planner weight that does not exist, or a value it cannot take."""
