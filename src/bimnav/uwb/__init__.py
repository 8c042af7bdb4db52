"""UWB asset localization by inverted trilateration from the robot's own poses."""

from bimnav.uwb.trilateration import DegenerateGeometryError, Trilateration, WholeFit, fit_all, trilaterate
from bimnav.uwb.windows import Detection, calibrate_bias, combine, ellipse, gate_spikes, locate, locate_streams, windows_of

__all__ = [
    "DegenerateGeometryError",
    "Detection",
    "Trilateration",
    "calibrate_bias",
    "combine",
    "ellipse",
    "fit_all",
    "gate_spikes",
    "locate",
    "locate_streams",
    "trilaterate",
    "windows_of",
    "WholeFit",
]
