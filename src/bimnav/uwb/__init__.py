"""UWB asset localization by inverted trilateration from the robot's own poses."""

from bimnav.uwb.trilateration import (
    DegenerateGeometryError,
    Trilateration,
    WholeFit,
    estimate_bias,
    fit_all,
    plain_fit,
    trilaterate,
)
from bimnav.uwb.windows import Detection, calibrate_bias, combine, ellipse, gate_spikes, locate, locate_streams, windows_of

__all__ = [
    "DegenerateGeometryError",
    "Detection",
    "Trilateration",
    "calibrate_bias",
    "combine",
    "ellipse",
    "estimate_bias",
    "fit_all",
    "gate_spikes",
    "locate",
    "locate_streams",
    "plain_fit",
    "trilaterate",
    "windows_of",
    "WholeFit",
]
