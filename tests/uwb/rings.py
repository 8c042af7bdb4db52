"""Synthetic tag paths round a beacon whose position is known exactly."""

from __future__ import annotations

import numpy as np

BEACON = np.array([4.0, 1.5, 1.2])


def ring(n=70, centre=(3.0, 1.0), radius=2.0, z=0.78):
    """``n`` tag positions evenly round a circle at height ``z``."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), np.full(n, z)])
