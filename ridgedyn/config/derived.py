"""Quantities derived from configuration values that the validation pass needs (pure math, no FE)."""
from __future__ import annotations

import math


def fillet_drop(width: float, height: float, radius: float) -> tuple[float, float, float]:
    """Geometry of a circular fillet of ``radius`` in the apex of a triangular ridge.

    Parameters
    ----------
    width, height
        Ridge base width and height (m).
    radius
        Fillet radius (m).

    Returns
    -------
    half_tangent : float
        Horizontal distance (m) from the apex axis to the tangent points.
    tangent_drop : float
        Height (m) of the apex above the tangent points.
    apex_drop : float
        How much lower (m) the filleted apex is than the sharp one.
    """
    half = width / 2
    a = math.atan2(half, height)  # half apex angle
    t = radius / math.tan(a)      # tangent length along the flank from the sharp apex
    return t * math.sin(a), t * math.cos(a), radius / math.sin(a) - radius

