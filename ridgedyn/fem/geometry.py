"""Ridged-skin geometry: dimensions and ridge profiles.

The section spans ``0 <= x <= n_ridges * ridge_period``; the slab occupies
``0 <= y <= skin_thickness`` (base at ``y = 0``, fixed) and ridge ``k`` (0-based)
is a bump on ``[k w, (k+1) w]`` with its apex at ``x = (k + 1/2) w``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridgedyn.config import GeometryConfig
from ridgedyn.config.derived import fillet_drop  # noqa: F401 (part of the geometry API)


@dataclass(frozen=True)
class RidgeGeometry:
    """Dimensions of the ridged skin section (SI).

    Attributes
    ----------
    n_ridges : int
    ridge_period, ridge_height, skin_thickness : float
        Metres. ``ridge_period`` is the centre-to-centre spacing of the ridges (the thesis's print
        width pwd); each ridge's base spans one period. ``ridge_width`` is its deprecated name.
    profile : str
        ``"triangle"``, ``"rounded"``, ``"trapezoid"`` (flat-topped ridge) or ``"flat"``.
    tip_radius : float
        Fillet radius of the rounded profile (m).
    top_width : float
        Width of the flat summit of the trapezoid profile (m), ``< ridge_period``.
    """

    n_ridges: int = 20
    ridge_period: float = 0.0254 / 64
    ridge_height: float = 0.0254 / 128
    skin_thickness: float = 0.0254 / 16
    profile: str = "triangle"
    tip_radius: float = 40e-6
    top_width: float = 0.0254 / 128

    @classmethod
    def from_config(cls, g: GeometryConfig) -> "RidgeGeometry":
        return cls(g.n_ridges, g.ridge_period, g.ridge_height, g.skin_thickness, g.ridge_profile, g.tip_radius,
                   g.top_width)

    @property
    def ridge_width(self) -> float:
        """Deprecated name of :attr:`ridge_period` (warns)."""
        from ridgedyn.errors import DeprecatedKeyWarning
        import warnings

        warnings.warn("RidgeGeometry.ridge_width is deprecated: use ridge_period (the ridge period)",
                      DeprecatedKeyWarning, stacklevel=2)
        return self.ridge_period

    @property
    def width(self) -> float:
        """Total width of the section (m)."""
        return self.n_ridges * self.ridge_period

    @property
    def apex_x(self) -> np.ndarray:
        """x of each ridge apex, shape ``(n_ridges,)`` (m), left to right."""
        return (np.arange(self.n_ridges) + 0.5) * self.ridge_period

    @property
    def apex_y(self) -> float:
        """y of the apexes (m): top of the slab plus the (possibly filleted) ridge height."""
        if self.profile == "flat":
            return self.skin_thickness
        if self.profile == "rounded":
            return self.skin_thickness + self.ridge_height - fillet_drop(
                self.ridge_period, self.ridge_height, self.tip_radius)[2]
        return self.skin_thickness + self.ridge_height

    def top_height(self, x: np.ndarray) -> np.ndarray:
        """Height (m) of the ridge above the slab at ``x``, shape as ``x``."""
        x = np.asarray(x, dtype=float)
        if self.profile == "flat":
            return np.zeros_like(x)
        w, h = self.ridge_period, self.ridge_height
        xi = np.abs(np.mod(x, w) - w / 2)          # distance from the nearest apex axis
        tri = h * np.clip(1 - xi / (w / 2), 0.0, 1.0)
        if self.profile == "triangle":
            return tri
        if self.profile == "trapezoid":
            a = self.top_width / 2
            return h * np.clip((w / 2 - xi) / (w / 2 - a), 0.0, 1.0)
        xt, yt_drop, _ = fillet_drop(w, h, self.tip_radius)
        a = math.atan2(w / 2, h)
        yc = h - self.tip_radius / math.sin(a)      # fillet centre height above the slab
        arc = yc + np.sqrt(np.maximum(self.tip_radius ** 2 - xi ** 2, 0.0))
        return np.where(xi < xt, arc, tri)
