"""Pose estimation: particle filter on the BIM grid, EKF, and the glass-zone bridge."""

from bimnav.localization.bridge import LocalizationMode, LocalizedPose
from bimnav.localization.ekf import PoseEkf
from bimnav.localization.particle_filter import AmclConfig, ParticleFilter

__all__ = ["AmclConfig", "LocalizationMode", "LocalizedPose", "ParticleFilter", "PoseEkf"]
