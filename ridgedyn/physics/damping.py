"""Rayleigh damping ``C = alpha M + beta K`` and the stable time step of the explicit scheme.

The central-difference scheme evaluates the damping force with the lagged
half-step velocity. For one mode ``x'' + 2 zeta w x' + w^2 x = 0`` its
recurrence ``x+ = (2 - 2 zeta w h - w^2 h^2) x - (1 - 2 zeta w h) x-`` is
stable (Jury criterion) iff

    w h < 2 (sqrt(1 + zeta^2) - zeta),

so stiffness-proportional damping (``zeta(w) = alpha / (2 w) + beta w / 2``
grows with ``w``) shrinks the time step at the top of the spectrum. The
default anchors (5 % at 100 Hz and 20 kHz) keep ``zeta(w_max)`` small enough
that the step stays within ~30 % of the undamped limit on the default meshes.
"""
from __future__ import annotations

import math

from ridgedyn.config import ConfigError


def rayleigh_coefficients(zeta: float, f1: float, f2: float) -> tuple[float, float]:
    """``(alpha, beta)`` giving damping ratio ``zeta`` at ``f1`` and ``f2`` (Hz).

    Returns
    -------
    alpha : float
        Mass-proportional coefficient (1/s).
    beta : float
        Stiffness-proportional coefficient (s).
    """
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    return 2 * zeta * w1 * w2 / (w1 + w2), 2 * zeta / (w1 + w2)


def modal_damping_ratio(omega, alpha: float, beta: float):
    """Damping ratio of a mode of angular frequency ``omega`` (rad/s) under Rayleigh damping."""
    return alpha / (2 * omega) + beta * omega / 2


def stable_time_step(omega_max: float, alpha: float = 0.0, beta: float = 0.0) -> float:
    """Largest stable step (s) of lagged-damping central difference for the top mode ``omega_max`` (rad/s)."""
    z = modal_damping_ratio(omega_max, alpha, beta)
    return 2.0 / omega_max * (math.sqrt(1 + z * z) - z)


def choose_time_step(dt_user: float, dt_stable: float, safety: float, sample_period: float) -> tuple[float, int]:
    """The step actually used and the number of steps per output sample.

    The step divides the sample period exactly (so every sample falls on a step):
    ``dt = sample_period / n_sub`` with ``n_sub = ceil(sample_period / target)``, where
    ``target`` is ``dt_user`` or, when it is 0, ``safety * dt_stable``.

    Raises
    ------
    ConfigError
        When ``dt_user`` exceeds the stable limit.
    """
    if dt_user > dt_stable:
        raise ConfigError(f"dynamic.dt must be in [0, {dt_stable:.4g}] (the stable limit of this mesh, material and "
                          f"damping), got {dt_user!r}")
    target = dt_user if dt_user > 0 else safety * dt_stable
    n_sub = max(1, int(math.ceil(sample_period / target * (1 - 1e-12))))
    return sample_period / n_sub, n_sub
