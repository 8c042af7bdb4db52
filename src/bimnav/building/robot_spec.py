"""The robot's profile: its size, limits, sensors and what it can climb — one place for each number.

Every module that needs a dimension of the robot (the grid's inflation, the doors it fits through,
the controller's footprint, the simulator, the UWB survey's tag height) reads it from a
:class:`RobotSpec`. The Clearpath Jackal of the paper is the default; :func:`load_robot_profile`
takes a built-in profile by name or the user's own TOML file::

    # my-robot.toml: any field of RobotSpec; those left out keep the Jackal's value
    name = "my-robot"
    length_m = 0.7
    width_m = 0.55
    climbs = ["ramp"]
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from bimnav.errors import BimnavError

CLIMBABLE = ("ramp", "stair", "lift")  # kinds of vertical connection a robot may be able to take


@dataclass(frozen=True)
class RobotSpec:
    """A ground robot, in metres, seconds and radians.

    >>> JACKAL.inscribed_radius_m
    0.215
    >>> JACKAL.front_m
    0.255
    """

    name: str = "jackal"
    length_m: float = 0.51
    width_m: float = 0.43
    max_speed_mps: float = 1.0  # the limits its own controller applies
    max_turn_radps: float = 2.0
    max_accel_mps2: float = 1.0
    max_turn_accel_radps2: float = 4.0
    # what it must keep clear of, above its floor: the grid takes walls, columns and windows in this band
    obstacle_band_m: tuple[float, float] = (0.05, 1.0)
    door_margin_m: float = 0.1  # free on each side of it in a doorway
    lidar_beams: int = 360
    lidar_range_m: tuple[float, float] = (0.1, 30.0)
    lidar_height_m: float = 0.35  # its scan plane above the floor (the 3-D view draws the scan there)
    uwb_tag_height_m: float = 0.78  # the paper's Pozyx tag
    climbs: tuple[str, ...] = ("lift", "ramp")  # of CLIMBABLE: a wheeled robot rides lifts and drives ramps

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("name", "climbs"):
                continue
            if not all(math.isfinite(v) and v >= 0 for v in (value if isinstance(value, tuple) else (value,))):
                raise BimnavError(f"robot profile {self.name!r}: {f.name} must be non-negative, got {value!r}")
        if min(self.length_m, self.width_m, self.max_speed_mps, self.lidar_beams) <= 0:
            raise BimnavError(f"robot profile {self.name!r}: length, width, speed and lidar beams must be positive")
        unknown = set(self.climbs) - set(CLIMBABLE)
        if unknown:
            raise BimnavError(f"robot profile {self.name!r}: climbs {sorted(unknown)}; known: {', '.join(CLIMBABLE)}")

    @property
    def inscribed_radius_m(self) -> float:
        """Half its width: the grid is inflated by this."""
        return self.width_m / 2

    @property
    def circumscribed_radius_m(self) -> float:
        """Half its diagonal: the room it needs to turn on the spot."""
        return math.hypot(self.length_m, self.width_m) / 2

    @property
    def front_m(self) -> float:
        """From its centre to its front."""
        return self.length_m / 2

    @property
    def min_door_width_m(self) -> float:
        """The narrowest door it passes: its width and a margin each side."""
        return self.width_m + 2 * self.door_margin_m


JACKAL = RobotSpec()
WHEELED = replace(JACKAL, name="wheeled")  # the Jackal by its kind: lifts and ramps, no stairs
# a quadruped of Spot's size: it takes stairs as well
LEGGED = replace(JACKAL, name="legged", length_m=1.1, width_m=0.5, max_speed_mps=1.6, max_turn_radps=1.5,
                 climbs=("lift", "ramp", "stair"))
PROFILES = {"jackal": JACKAL, "wheeled": WHEELED, "legged": LEGGED}


def load_robot_profile(name_or_path: str | Path) -> RobotSpec:
    """A built-in profile by name (``jackal``, the default; ``wheeled``, the same robot by its kind; ``legged``,
    which also climbs stairs), or a TOML file of :class:`RobotSpec` fields."""
    key = str(name_or_path)
    if key.lower() in PROFILES:
        return PROFILES[key.lower()]
    path = Path(name_or_path)
    if not path.is_file():
        raise BimnavError(f"robot profile {key!r}: neither a built-in profile ({', '.join(PROFILES)}) nor a file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise BimnavError(f"{path}: not a TOML robot profile ({exc})") from None
    known = [f.name for f in fields(RobotSpec)]
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise BimnavError(f"{path}: unknown robot profile field(s) {', '.join(unknown)}; "
                          f"known: {', '.join(known)}")
    values: dict[str, Any] = {"name": path.stem}  # a file without a name is named after itself
    values.update((key, _field_value(path, key, value, getattr(JACKAL, key))) for key, value in data.items())
    return replace(JACKAL, **values)


def _field_value(path: Path, key: str, value, default):
    """``value`` from the file, of the type of the field's ``default``, or an error naming it."""
    def number(v) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if isinstance(default, str):
        if not isinstance(value, str):
            raise BimnavError(f"{path}: {key} must be text, got {value!r}")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, list):
            raise BimnavError(f"{path}: {key} must be a list, got {value!r}")
        kind = str if key == "climbs" else (int, float)
        if not all(isinstance(v, kind) and (kind is str or number(v)) for v in value):
            raise BimnavError(f"{path}: {key} must be a list of {'names' if kind is str else 'numbers'}, "
                              f"got {value!r}")
        return tuple(float(v) if kind is not str else v for v in value)
    if not number(value):
        raise BimnavError(f"{path}: {key} must be a number, got {value!r}")
    return type(default)(value)
