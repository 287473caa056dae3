"""Shared finite element core: P2 plane elasticity assembled with scikit-fem.

One builder, :func:`assemble_elasticity`, feeds both the quasi-static cascade
(through :func:`condense`) and the explicit dynamic solver (through
``M_lumped``). It accepts any scikit-fem ``MeshTri``.

Units: SI. Displacement DOFs in metres, forces in newtons (per ``depth``
metres out of plane), stiffness N/m, mass kg.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, MeshTri, asm
from skfem.helpers import dot
from skfem.models.elasticity import lame_parameters, linear_elasticity


@BilinearForm
def _mass(u, v, w):
    return w.rho * dot(u, v)


def plane_lame(E: float, nu: float, plane: str = "strain") -> tuple[float, float]:
    """Lamé parameters (Pa) of the 2D idealisation.

    Plane strain uses the 3D values; plane stress replaces lambda by
    ``2 lambda mu / (lambda + 2 mu)``.
    """
    lam, mu = lame_parameters(E, nu)
    if plane == "stress":
        lam = 2 * lam * mu / (lam + 2 * mu)
    elif plane != "strain":
        raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")
    return lam, mu


def hrz_lumping(M: sp.spmatrix, ncomp: int = 2) -> np.ndarray:
    """Hinton-Rock-Zienkiewicz diagonal lumping of a consistent mass matrix.

    The diagonal is scaled, per displacement component, so that it sums to the
    total mass. For affine (straight-sided) P2 triangles the element-wise and
    the global scaling coincide, because every element diagonal is its area
    times the same reference pattern. All entries are positive, unlike the
    row-sum lumping (which gives P2 vertices zero mass).

    Parameters
    ----------
    M : sparse (ndof, ndof)
        Consistent mass (kg), interleaved components (as scikit-fem's
        ``ElementVector``: dof ``ncomp*i + c``).

    Returns
    -------
    ndarray, shape (ndof,)
        Lumped masses (kg).
    """
    d = M.diagonal().copy()
    ones = np.zeros((M.shape[0], ncomp))
    for c in range(ncomp):
        ones[c::ncomp, c] = 1.0
    total = np.array([ones[:, c] @ (M @ ones[:, c]) for c in range(ncomp)])
    for c in range(ncomp):
        d[c::ncomp] *= total[c] / d[c::ncomp].sum()
    return d


@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled plane-elasticity model.

    Attributes
    ----------
    K : csr_matrix, shape (ndof, ndof)
        Stiffness (N/m), ``depth`` included.
    M : csr_matrix, shape (ndof, ndof)
        Consistent mass (kg).
    M_lumped : ndarray, shape (ndof,)
        HRZ-lumped mass (kg).
    basis : skfem.Basis
        Vector P2 basis; ``basis.doflocs`` (2, ndof) are the DOF positions (m).
    E, nu, rho, depth : float
    plane : str
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    M_lumped: np.ndarray
    basis: Basis
    E: float
    nu: float
    rho: float
    depth: float
    plane: str
    sets: dict = field(default_factory=dict)

    @property
    def ndof(self) -> int:
        return self.K.shape[0]

    @property
    def mesh(self) -> MeshTri:
        return self.basis.mesh

    def dofs_on(self, boundary: str) -> np.ndarray:
        """All DOFs (both components, vertices and edge mid-nodes) on a named boundary."""
        return np.sort(self.basis.get_dofs(boundary).all())


def assemble_elasticity(mesh: MeshTri, *, E: float, nu: float, rho: float, depth: float = 1.0,
                        plane: str = "strain") -> FEModel:
    """Assemble P2 linear elasticity on any scikit-fem ``MeshTri``.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Coordinates in metres.
    E : float
        Young's modulus (Pa), > 0.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    rho : float
        Density (kg/m^3), > 0.
    depth : float
        Out-of-plane thickness (m); K and M scale linearly with it.
    plane : {"strain", "stress"}

    Returns
    -------
    FEModel
    """
    if not (E > 0 and -1 < nu < 0.5 and rho > 0 and depth > 0):
        raise ValueError(f"need E > 0, -1 < nu < 0.5, rho > 0, depth > 0; got {E=}, {nu=}, {rho=}, {depth=}")
    basis = Basis(mesh, ElementVector(ElementTriP2()))
    lam, mu = plane_lame(E, nu, plane)
    K = (depth * asm(linear_elasticity(lam, mu), basis)).tocsr()
    M = (depth * asm(_mass, basis, rho=rho)).tocsr()
    return FEModel(K, M, hrz_lumping(M), basis, E, nu, rho, depth, plane)


def _element_local(form, basis, **kw) -> np.ndarray:
    a = form.elemental(basis, **kw).tolocal()
    return a if a.shape[0] == basis.nelems else np.moveaxis(a, -1, 0)


def element_stiffness(fe: FEModel) -> np.ndarray:
    """Element stiffness matrices (N/m) of ``fe``, shape (nelems, 12, 12), ordered as ``fe.basis.element_dofs``."""
    lam, mu = plane_lame(fe.E, fe.nu, fe.plane)
    return fe.depth * _element_local(linear_elasticity(lam, mu), fe.basis)


def element_mass(fe: FEModel) -> np.ndarray:
    """Consistent element mass matrices (kg) of ``fe``, shape (nelems, 12, 12)."""
    return fe.depth * _element_local(_mass, fe.basis, rho=fe.rho)


def reaction(K: sp.spmatrix, u: np.ndarray, dofs: np.ndarray, f: np.ndarray | None = None) -> np.ndarray:
    """Reaction force (N) on ``dofs``: ``(K u - f)[dofs]``; the force the supports exert on the body."""
    r = K @ u
    if f is not None:
        r = r - f
    return r[dofs]


@dataclass(frozen=True, eq=False)
class Condensed:
    """Static condensation of K onto a set of retained DOFs.

    ``S`` maps retained displacements to the forces that must act on them when
    every other DOF is free of load (and ``fixed`` DOFs are zero):
    ``f_keep = S @ u_keep``. ``recover`` returns the full displacement field.
    """

    S: np.ndarray
    keep: np.ndarray
    interior: np.ndarray
    ndof: int
    _solve: object
    _K_ik: sp.csr_matrix

    def recover(self, u_keep: np.ndarray, f_interior: np.ndarray | None = None) -> np.ndarray:
        """Full displacement (ndof,) from retained values ``u_keep`` (and optional interior loads)."""
        rhs = -(self._K_ik @ u_keep)
        if f_interior is not None:
            rhs = rhs + f_interior
        u = np.zeros(self.ndof)
        u[self.keep] = u_keep
        u[self.interior] = self._solve(rhs)
        return u


def spd_factorized(A: sp.spmatrix):
    """Factorise a sparse symmetric positive-definite matrix once; return ``solve(b)`` for vector or matrix ``b``.

    SuperLU in symmetric mode (minimum-degree ordering on A + A^T, diagonal
    pivoting): on the skin meshes this has ~40 % less fill and factorises
    ~1.5x faster than the default COLAMD column ordering.
    """
    lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                   options=dict(SymmetricMode=True))
    return lu.solve


def condense(K: sp.spmatrix, keep: np.ndarray, fixed: np.ndarray) -> Condensed:
    """Schur complement of ``K`` onto ``keep`` with ``fixed`` DOFs clamped, one sparse factorisation.

    Parameters
    ----------
    K : sparse (ndof, ndof)
    keep : int array (nk,)
        Retained DOFs, in the order of the rows of ``S``.
    fixed : int array
        Clamped DOFs (zero displacement), removed.

    Returns
    -------
    Condensed
        ``S = K_kk - K_ki K_ii^{-1} K_ik``, dense (nk, nk), symmetric.
    """
    K = sp.csr_matrix(K)
    keep = np.asarray(keep, dtype=np.int64)
    mask = np.ones(K.shape[0], bool)
    mask[keep] = False
    mask[np.asarray(fixed, dtype=np.int64)] = False
    interior = np.nonzero(mask)[0]
    K_ii = K[interior][:, interior].tocsc()
    K_ik = K[interior][:, keep].tocsr()
    solve = spd_factorized(K_ii)
    X = solve(K_ik.toarray()) if keep.size else np.zeros((interior.size, 0))
    S = K[keep][:, keep].toarray() - K_ik.T @ X
    S = 0.5 * (S + S.T)
    return Condensed(S, keep, interior, K.shape[0], solve, K_ik)


def natural_frequencies(K: sp.spmatrix, M: sp.spmatrix | np.ndarray, free: np.ndarray, n: int = 6,
                        return_modes: bool = False):
    """Lowest natural frequencies (Hz) by a shift-invert Lanczos eigen-solve on the free DOFs.

    Parameters
    ----------
    K : sparse (ndof, ndof)
    M : sparse (ndof, ndof) or ndarray (ndof,) of lumped masses
    free : int array
        Unconstrained DOFs.
    n : int
        Number of frequencies.

    Returns
    -------
    f : ndarray (n,)
        Frequencies in Hz, ascending.
    modes : ndarray (ndof, n), if ``return_modes``
        Mass-normalised mode shapes (zero on constrained DOFs).
    """
    Kf = sp.csr_matrix(K)[free][:, free]
    Mf = sp.diags(M[free]) if np.ndim(M) == 1 else sp.csr_matrix(M)[free][:, free]
    n = min(n, len(free) - 2)
    w2, v = spla.eigsh(Kf.tocsc(), k=n, M=Mf.tocsc(), sigma=0.0, which="LM", v0=_start_vector(len(free)))
    return eigen_result(w2, v, free, K.shape[0], return_modes)


def max_angular_frequency(K: sp.spmatrix, m_lumped: np.ndarray, free: np.ndarray) -> float:
    """Largest omega (rad/s) of ``M_lumped^-1 K`` on the free DOFs (Lanczos on the symmetric form)."""
    d = 1 / np.sqrt(m_lumped[free])
    A = sp.diags(d) @ sp.csr_matrix(K)[free][:, free] @ sp.diags(d)
    lam = spla.eigsh(A, k=1, which="LA", return_eigenvectors=False, tol=1e-8, v0=_start_vector(A.shape[0]))[0]
    return float(np.sqrt(lam))


def _start_vector(n: int) -> np.ndarray:
    """Fixed Lanczos start vector (seeded), so eigen-solves, and the time steps taken from them, repeat bit for bit."""
    return np.random.default_rng(12345).standard_normal(n)


def eigen_result(w2: np.ndarray, v: np.ndarray, free: np.ndarray, ndof: int, return_modes: bool):
    """Frequencies (Hz, ascending) of a generalised eigen-solve on the free DOFs, and optionally the modes.

    Parameters
    ----------
    w2 : (n,) eigenvalues omega^2 (rad^2/s^2); v : (nfree, n) eigenvectors on the free DOFs.
    free : (nfree,) free DOF indices; ndof : total DOF count.

    Returns
    -------
    f : (n,) frequencies (Hz), or ``(f, modes)`` with modes (ndof, n), zero on constrained DOFs.
    """
    order = np.argsort(w2)
    f = np.sqrt(np.abs(w2[order])) / (2 * np.pi)
    if not return_modes:
        return f
    modes = np.zeros((ndof, v.shape[1]))
    modes[free] = v[:, order]
    return f, modes
