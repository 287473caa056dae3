"""A lumped, compressible fluid layer between the skin's inner face and a rigid core.

Model
-----
The skin's inner face (the mesh's ``base`` boundary, ``y = 0``) rests on a fluid
layer of thickness ``t_f`` over a rigid core. The layer is sealed at the ends of
the section: the skin's ``left`` and ``right`` faces slide on the core's walls
(their x-DOFs are fixed, their y-DOFs free), so the fluid carries every vertical
load and ``pressure x area = load`` holds exactly in equilibrium. The enclosed
volume (per ``depth`` out of plane) changes by

    dV = b . u - A u_c,      b_j = depth * integral_base N_j ds   (m^2, y-DOFs of the base),

with ``A = width x depth`` (``sum b = A``: the P2 facet load weights are a
partition of unity) and ``u_c`` the core's vertical displacement (0 in
displacement control). The fluid pressure (gauge, relative to the stress-free
reference state) is

    p = -K_f dV / V,     V = A t_f,

and it pushes on the skin with the consistent nodal force ``p b`` and on the core
with ``-p A``. Its stiffness is rank one, ``kappa B B^T`` with ``kappa = K_f / V``
and ``B = (b, -A)``; the stored energy is ``p^2 V / (2 K_f) = kappa dV^2 / 2``.

Why lumped
----------
A uniform pressure needs the layer to be acoustically compact: the sound speed
``c = sqrt(K_f / rho_f)`` (water: 1480 m/s) gives a wavelength ``c / f`` of 1.5 m
at 1 kHz and 0.15 m at 10 kHz, against a section a few mm wide and a layer
a few mm thick, so the pressure is uniform to ``O((k L)^2) ~ 1e-3`` over the
band (:func:`compactness`). The fluid's viscosity and inertia are left out.

Time stepping
-------------
The rank-one term is integrated with the trapezoidal average
``p_bar = -kappa (s_{n+1} + 2 s_n + s_{n-1}) / 4`` (``s = dV``): one scalar equation
per step (Sherman-Morrison on the lumped mass), unconditionally stable, so
even an almost incompressible fluid does not shrink the explicit step. Its discrete
energy ``kappa ((s_n + s_{n+1}) / 2)^2 / 2`` enters the energy balance exactly.
"""
from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class FluidLayer(eqx.Module):
    """The fluid layer as the explicit solver uses it.

    Attributes
    ----------
    dofs : int (nb,)
        y-DOFs of the skin's inner face; ``w`` (nb,) their volume weights (m^2).
    b, mb : (ndof,)
        The volume vector ``b`` at full length, and ``M^-1 b`` (0 on constrained DOFs): dense
        products cost less in the step than gathers and scatters of the base DOFs.
    kappa : float
        ``K_f / V`` (Pa/m^3).
    area : float
        Core face area ``A`` (m^2).
    core_mass : float
        Mass of the moving core (kg; force control), else 0.
    bmb : float
        ``B . M^-1 B`` (m^4/kg), lumped masses of the free DOFs (and the core).
    volume : float
        ``V`` (m^3).
    """

    dofs: jnp.ndarray
    w: jnp.ndarray
    b: jnp.ndarray
    mb: jnp.ndarray
    kappa: jnp.ndarray = eqx.field(converter=jnp.asarray)
    area: jnp.ndarray = eqx.field(converter=jnp.asarray)
    core_mass: jnp.ndarray = eqx.field(converter=jnp.asarray)
    bmb: jnp.ndarray = eqx.field(converter=jnp.asarray)
    volume: jnp.ndarray = eqx.field(converter=jnp.asarray)

    def pressure(self, s):
        """Gauge pressure (Pa) for a volume change ``s`` (m^3)."""
        return -self.kappa * s

    def energy(self, s):
        """Stored energy (J) at volume change ``s``."""
        return 0.5 * self.kappa * s * s


def volume_weights(fe) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, b)``: y-DOFs of the ``base`` boundary and their volume weights (m^2), ``dV = b . u[dofs]``.

    Consistent P2 facet weights ``depth * integral N_j |n_y| ds`` (1/6, 2/3, 1/6 of each facet length).
    """
    from skfem import ElementTriP2, ElementVector, FacetBasis, LinearForm, asm

    fb = FacetBasis(fe.mesh, ElementVector(ElementTriP2()), facets=fe.mesh.boundaries["base"])
    w = fe.depth * np.asarray(asm(LinearForm(lambda v, p: v[1] * abs(p.n[1])), fb))
    dofs = np.nonzero(np.abs(w) > 0)[0]
    return dofs.astype(np.int64), w[dofs]


def fixed_dofs(model) -> np.ndarray:
    """DOFs held by the core when the skin floats on the fluid: the x-DOFs of the ``left`` and ``right`` faces."""
    from ridgedyn.fem.model import boundary_dof_pairs

    fe = model.fe
    return np.unique(np.concatenate([boundary_dof_pairs(fe, side)[:, 0] for side in ("left", "right")]))


def layer_volume(area: float, thickness: float) -> float:
    """``V = A t_f`` (m^3)."""
    return area * thickness


def stiffness_vector(fe, kappa: float) -> tuple[np.ndarray, float]:
    """``(b, kappa)`` with ``b`` the full-length (ndof,) volume vector: the fluid adds ``kappa b b^T`` to K."""
    dofs, w = volume_weights(fe)
    b = np.zeros(fe.ndof)
    b[dofs] = w
    return b, kappa


def compactness(bulk_modulus: float, density: float, size: float, f_max: float) -> float:
    """``k L = 2 pi f_max L / c`` of a layer of size ``L`` (m): << 1 for a uniform (lumped) pressure."""
    c = math.sqrt(bulk_modulus / density)
    return 2 * math.pi * f_max * size / c


def natural_frequencies(K, M, free, b, kappa: float, n: int = 6, return_modes: bool = False,
                        shift_hz: float = 1.0):
    """Lowest natural frequencies (Hz) of ``K + kappa b b^T`` on ``free`` (shift-invert Lanczos).

    On the fluid the skin's vertical translation is held by the fluid alone, so ``K`` is singular
    on ``free``: the shift-invert operator ``(K + kappa b b^T - sigma M)^-1`` uses a negative shift
    ``sigma = -(2 pi shift_hz)^2`` (``K - sigma M`` is then positive definite and sparse) and adds the
    rank-one term by Sherman-Morrison, so the dense matrix is never formed.

    Parameters
    ----------
    K : sparse (ndof, ndof); M : sparse (ndof, ndof) or (ndof,) lumped masses
    free : int array
    b : (ndof,) volume vector (m^2); kappa : float (Pa/m^3)
    """
    from ridgedyn.fem.assembly import _start_vector, eigen_result, spd_factorized

    Kf = sp.csc_matrix(sp.csr_matrix(K)[free][:, free])
    Mf = sp.diags(M[free]) if np.ndim(M) == 1 else sp.csr_matrix(M)[free][:, free]
    bf = np.asarray(b, float)[free]
    sigma = -(2 * np.pi * shift_hz) ** 2
    solve = spd_factorized(Kf - sigma * Mf)
    kb = solve(bf)
    denom = 1.0 + kappa * bf @ kb

    def op(x):
        y = solve(x)
        return y - kb * (kappa * (bf @ y) / denom)

    N = len(free)
    OP = spla.LinearOperator((N, N), matvec=op, dtype=float)
    A = spla.LinearOperator((N, N), matvec=lambda x: Kf @ x + kappa * bf * (bf @ x), dtype=float)
    n = min(n, N - 2)
    w2, v = spla.eigsh(A, k=n, M=Mf, sigma=sigma, which="LM", OPinv=OP, v0=_start_vector(N))
    return eigen_result(w2, v, free, K.shape[0], return_modes)


def static_solve(K, free, b, kappa: float, f):
    """``(u, p)``: static equilibrium ``K u = f + p b``, ``p = -kappa b.u`` on ``free``.

    Bordered sparse system in ``(u, p)`` (``K`` alone is singular on the fluid: the fluid holds the
    skin's vertical translation); with ``kappa = inf`` it is the incompressible (volume-preserving) limit.
    """
    Kf = sp.csr_matrix(K)[free][:, free]
    bf = np.asarray(b, float)[free][:, None]
    c = 0.0 if np.isinf(kappa) else 1.0 / kappa
    A = sp.bmat([[Kf, -sp.csr_matrix(bf)], [sp.csr_matrix(bf.T), sp.csr_matrix([[c]])]]).tocsc()
    x = spla.spsolve(A, np.concatenate([np.asarray(f, float)[free], [0.0]]))
    u = np.zeros(K.shape[0])
    u[free] = x[:-1]
    return u, float(x[-1])


def skin_modes(model, core, n: int = 6, lumped: bool = False, return_modes: bool = False):
    """Lowest natural frequencies (Hz) of the skin on its core, with the core held fixed.

    ``core.model = 'rigid'``: the base is clamped. ``'fluid'``: the base floats on the fluid (rank-one
    stiffness ``kappa b b^T``), the side faces slide on the core's walls.

    Parameters
    ----------
    model : SkinModel
    core : CoreConfig
    n : int
    lumped : bool
        HRZ-lumped mass (as the explicit solver) instead of the consistent mass.
    """
    from ridgedyn.fem.assembly import natural_frequencies as rigid_frequencies

    fe = model.fe
    M = fe.M_lumped if lumped else fe.M
    if core.model != "fluid":
        return rigid_frequencies(fe.K, M, model.free, n, return_modes=return_modes)
    free = np.setdiff1d(np.arange(fe.ndof), fixed_dofs(model))
    area = float(model.geometry.width) * fe.depth
    b, kappa = stiffness_vector(fe, core.fluid_bulk_modulus / layer_volume(area, core.fluid_thickness))
    return natural_frequencies(fe.K, M, free, b, kappa, n, return_modes=return_modes)
