"""UWB asset localization by inverted trilateration from the robot's own poses."""

from bimnav.uwb.trilateration import DegenerateGeometryError, Trilateration, trilaterate
from bimnav.uwb.windows import Detection, calibrate_bias, combine, ellipse, gate_spikes, locate, windows_of

__all__ = [
    "DegenerateGeometryError",
    "Detection",
    "Trilateration",
    "calibrate_bias",
    "combine",
    "ellipse",
    "gate_spikes",
    "locate",
    "trilaterate",
    "windows_of",
]
