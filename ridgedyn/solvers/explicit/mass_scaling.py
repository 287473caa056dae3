"""Selective mass scaling: add density only to the elements that limit the explicit time step.

The stable step of central difference is ``2 / omega_max`` with ``omega_max`` the top
frequency of ``M_lumped^-1 K``. On a mesh with refined ridge tips that frequency lives
in the few smallest elements. Fixed selective mass scaling (Abaqus/Explicit's
"scale to target time increment") multiplies the density of each element whose own
top frequency exceeds a threshold by ``(omega_e / threshold)^2``, which brings it down
to the threshold and leaves every other element untouched.

The element frequencies bound the global one (Irons' element eigenvalue theorem,
``omega_max <= max_e omega_e``, valid because the global HRZ-lumped mass is the sum of
the element-lumped masses on straight-sided P2 triangles), so a threshold of
``2 / dt_target`` is always enough. It is usually more than enough: the threshold
is then raised (secant steps on the Lanczos value of the global ``omega_max``) as
long as the global undamped stable step stays at or above the target, which
minimises the added mass.

Added mass changes the dynamics of the scaled elements (their local modes drop to
about the target frequency); what it does to a band of interest must be checked
(``tests/test_mass_scaling.py`` and the slow mass-scaling study).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridgedyn.fem.assembly import element_mass, element_stiffness, max_angular_frequency


def element_lumped_masses(fe) -> np.ndarray:
    """HRZ-lumped mass of every element, shape (nelems, 12), kg; ordered as ``fe.basis.element_dofs``.

    Scattered over ``element_dofs`` they sum to ``fe.M_lumped``.
    """
    Me = element_mass(fe)
    d = np.einsum("eii->ei", Me)
    return d * (Me.sum(axis=(1, 2)) / d.sum(axis=1))[:, None]


def element_frequencies(fe) -> np.ndarray:
    """Top angular frequency (rad/s) of each element with its HRZ-lumped mass, shape (nelems,)."""
    Ke = element_stiffness(fe)
    s = 1.0 / np.sqrt(element_lumped_masses(fe))
    A = Ke * s[:, :, None] * s[:, None, :]
    return np.sqrt(np.linalg.eigvalsh(A)[:, -1])


def assemble_lumped(fe, factors: np.ndarray, me: np.ndarray | None = None) -> np.ndarray:
    """Lumped mass (kg, shape (ndof,)) with the density of element ``e`` multiplied by ``factors[e]``."""
    me = element_lumped_masses(fe) if me is None else me
    m = np.zeros(fe.ndof)
    np.add.at(m, fe.basis.element_dofs.T.ravel(), (me * np.asarray(factors)[:, None]).ravel())
    return m


@dataclass(frozen=True)
class MassScaling:
    """Result of :func:`scale_to_time_step`.

    Attributes
    ----------
    m : ndarray (ndof,)
        Scaled lumped mass (kg).
    factors : ndarray (nelems,)
        Density factor of each element (>= 1).
    omega_max : float
        Top angular frequency (rad/s) of the scaled ``M^-1 K`` on the free DOFs.
    added_mass_fraction : float
        Added mass / original mass of the whole section.
    n_scaled : int
        Number of scaled elements.
    omega_unscaled : float
        Top angular frequency (rad/s) of the unscaled ``M_lumped^-1 K``.
    """

    m: np.ndarray
    factors: np.ndarray
    omega_max: float
    added_mass_fraction: float
    n_scaled: int
    omega_unscaled: float

    @property
    def dt_stable_undamped(self) -> float:
        return 2.0 / self.omega_max


def scale_to_time_step(fe, free: np.ndarray, dt_target: float, iterations: int = 8) -> MassScaling:
    """Selective mass scaling with the least added mass such that ``2 / omega_max >= dt_target``.

    Parameters
    ----------
    fe : FEModel
    free : int array
        Free DOFs (the stability problem lives on them).
    dt_target : float
        Target undamped stable step (s), > 0.
    iterations : int
        Lanczos evaluations spent raising the threshold above the guaranteed ``2 / dt_target``.

    Returns
    -------
    MassScaling
        With all factors 1 when the unscaled mesh already meets the target.
    """
    if not dt_target > 0:
        raise ValueError(f"dt_target must be > 0, got {dt_target!r}")
    me = element_lumped_masses(fe)
    we = element_frequencies(fe)
    total = me.sum()

    def trial(threshold):
        f = np.maximum(1.0, (we / threshold) ** 2)
        m = assemble_lumped(fe, f, me)
        return f, m, max_angular_frequency(fe.K, m, free)

    ones = np.ones_like(we)
    w0 = max_angular_frequency(fe.K, fe.M_lumped, free)
    if 2.0 / w0 >= dt_target:
        return MassScaling(np.array(fe.M_lumped, dtype=float), ones, w0, 0.0, 0, w0)
    w_target = 2.0 / dt_target
    lo = w_target                    # feasible by the element bound
    best = trial(lo)
    hi = None                        # smallest infeasible threshold seen
    for _ in range(iterations):
        ratio = w_target / best[2]   # > 1: room to raise the threshold
        if ratio < 1 + 1e-3:
            break
        cand = lo * ratio if hi is None else min(lo * ratio, np.sqrt(lo * hi))  # secant, else bisect
        res = trial(cand)
        if res[2] <= w_target:
            lo, best = cand, res
        else:
            hi = cand
    f, m, w = best
    return MassScaling(m, f, float(w), float(((f - 1.0)[:, None] * me).sum() / total), int((f > 1).sum()), w0)
