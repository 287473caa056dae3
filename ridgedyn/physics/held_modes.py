"""The skin on its core as the dynamic solvers see it, and its natural frequencies with the contact held.

Active DOFs
-----------
Both dynamic solvers move the same DOFs (:func:`active_reduction`): on a rigid core in displacement
control the free DOFs (the base clamped); in force control one more column, the rigid core, ties
every base y-DOF with mass ``core_mass`` plus the base nodes' lumped masses. On the fluid core the
skin floats (every DOF but the side faces' x-DOFs is active) and, in force control, the core is an
active DOF of its own, of mass ``core_mass``, that only the fluid couples to the skin (its stiffness
``kappa B B^T``, ``B = (b, -A)``, :mod:`ridgedyn.physics.fluid_core`).

Held-contact modes
------------------
While the skin slides, the nodes in its contact patches cannot move into the surface and, in
sliding, move freely along it (at constant friction force ``mu Fn``, no tangential stiffness):
the linear modes of the sliding skin are those with the touching nodes' normal DOFs held
(``hold = "normal"``); a sticking patch holds both DOFs (``hold = "both"``). In force control the
lowest such mode is the core's bounce: the core's mass on the fluid and on the skin pressed
against the surface. :func:`held_contact_frequencies` computes them on the lumped mass both
solvers use. A Prony skin's stiffness depends on frequency: each frequency ``f`` is corrected to
the storage modulus there, ``K E'(2 pi f) / E_0`` (a fixed-point iteration, the fluid's stiffness
unchanged; by each mode's Rayleigh quotient, so one eigen-solve serves), which for the fingertip's arms
(4 ms, 70 ms, 1.4 s) moves a 1 kHz mode by about 0.1 %.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ridgedyn.physics import fluid_core
from ridgedyn.physics.sensors import base_y_dofs

__all__ = ["active_reduction", "held_contact_frequencies"]

#: Fixed-point iterations of the storage-modulus correction (scalar, per mode; the modulus changes by
#: under 1e-3 over the correction, so a handful converge it to round-off).
STORAGE_ITERATIONS = 8


def active_reduction(model, force: bool, core_mass: float, fluid: bool = False):
    """``(T, m_a, core_col)``: active-DOF reduction (ndof, na), active masses (kg), the core's column (or -1).

    Parameters
    ----------
    model : SkinModel
    force : bool
        Force control: the core is a rigid body of mass ``core_mass`` (kg).
    fluid : bool
        The fluid core (the skin floats; its side faces' x-DOFs are held), else the rigid base.
    """
    fe = model.fe
    m = np.asarray(fe.M_lumped, float)
    free = np.setdiff1d(np.arange(fe.ndof), fluid_core.fixed_dofs(model)) if fluid else np.asarray(model.free, np.int64)
    rows, cols = list(free), list(range(free.size))
    ma = list(m[free])
    core_col = -1
    if force:
        by = np.zeros(0, np.int64) if fluid else base_y_dofs(model)
        core_col = free.size
        rows += list(by)
        cols += [core_col] * by.size
        ma.append(core_mass + float(m[by].sum()))
    T = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(fe.ndof, len(ma)))
    return T, np.array(ma), core_col


def held_contact_frequencies(model, cfg, held_dofs: np.ndarray, n: int = 6, series=None) -> np.ndarray:
    """Lowest natural frequencies (Hz) of the skin on its core with the DOFs ``held_dofs`` held.

    Parameters
    ----------
    model : SkinModel
    cfg : Config
        Its ``core``, ``loading.mode`` and ``loading.core_mass`` set the active system.
    held_dofs : int array
        Mesh DOFs held at zero (e.g. the touching contact nodes' y-DOFs); those outside the active
        system are ignored.
    n : int
        Number of frequencies (at least 1; at most the held system's size less 2).
    series : PronySeries, optional
        A Prony skin: each frequency is taken at the storage modulus ``E'(2 pi f)`` of its own
        frequency (the instantaneous stiffness ``E_0`` is what the mesh assembles).

    Returns
    -------
    f : ndarray (n,)
        Ascending, Hz. A held system that can still translate (nothing held in force control) has
        a zero frequency.
    """
    fluid = cfg.core.model == "fluid"
    force = cfg.loading.mode == "force"
    T, ma, core_col = active_reduction(model, force, cfg.loading.core_mass, fluid)
    T = sp.csr_matrix(T)
    Ka = sp.csr_matrix(T.T @ model.fe.K @ T)
    B = np.zeros(ma.size)
    kappa = 0.0
    if fluid:
        area = float(model.geometry.width) * model.fe.depth
        b, kappa = fluid_core.stiffness_vector(
            model.fe, cfg.core.fluid_bulk_modulus / fluid_core.layer_volume(area, cfg.core.fluid_thickness))
        B = T.T @ b
        if force:
            B[core_col] = -area
    held_cols = np.unique(T[np.asarray(held_dofs, np.int64)].nonzero()[1]) if np.size(held_dofs) else np.zeros(0, int)
    keep = np.setdiff1d(np.arange(ma.size), held_cols)

    f, phi = fluid_core.natural_frequencies(Ka, ma, keep, B, kappa, n, return_modes=True)
    if series is None:
        return f
    # Rayleigh quotient of each mode at the storage modulus: w^2(r) = r phi.K.phi + kappa (B.phi)^2,
    # exact to second order in the change of the mode shape; its fixed point in w is a scalar iteration
    skin = np.einsum("ik,ik->k", phi, Ka @ phi)
    fl = kappa * (B @ phi) ** 2
    w = 2 * np.pi * np.asarray(f, float)
    for _ in range(STORAGE_ITERATIONS):
        storage = np.asarray(series.complex_modulus(w)[0], float)
        w = np.sqrt(np.maximum(storage * skin + fl, 0.0))
    return np.sort(w / (2 * np.pi))
