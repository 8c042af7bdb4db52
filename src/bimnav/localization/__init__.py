"""Pose estimation: particle filter on the BIM grid, EKF, and the glass-zone bridge."""
