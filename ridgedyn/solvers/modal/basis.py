"""Modal basis of the skin: mass-normalised modes below a cutoff, residual flexibility, on-disk cache.

The bulk is linear, ``M u'' + C u' + K u = B f``, on the *active* DOFs ``u = T a``
(``T`` keeps the free DOFs; in force mode one extra column ties every base y-DOF
into the rigid core). Modes solve ``(K + sum_j kappa_j b_j b_j^T) phi = w^2 M phi``
(an optional low-rank stiffness, e.g. a lumped fluid core) by spectrum slicing: shift-invert
Lanczos (:func:`scipy.sparse.linalg.eigsh`) in windows of about a hundred modes, each about its
own shift (one sparse LU of the shifted stiffness, the low-rank part by Sherman-Morrison), until
every mode with ``w / 2 pi <= cutoff`` is found; mass-normalised ``phi^T M phi = 1``, each
mode's residual checked.

The truncated modes still carry the static, local compliance under a contact
load. For the loads ``L`` (the columns of ``B_L``: unit vectors of the contact candidates' DOFs and
of the core, or any load vector, e.g. a fluid layer's volume vector) the residual flexibility is

    G = B_L^T K_s^-1 B_L - Phi_L diag(1 / (w^2 + s)) Phi_L^T,      K_s = K + s M,

which is ``sum_{k > m} phi_k phi_k^T / (w_k^2 + s)``, the static response of the
discarded modes; ``s = 0`` with the base clamped, and a tiny shift
``s = (1e-3 w_cutoff)^2`` in force mode or on a fluid core, where the rigid core or the floating skin
makes ``K`` singular
(relative error ``s / w_k^2 <= 1e-6``). ``Psi = K_s^-1 B_L - Phi diag(1/(w^2+s)) Phi_L^T``
is the residual displacement field, used through observation rows ``O`` (contact
positions, base reactions, stress probes) as ``O Psi``.

Everything is cached as ``.npz`` under a key that hashes the arrays it depends on
(stiffness, masses, reduction, low-rank terms, cutoff, shift, load DOFs,
observation rows) and the package version.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ridgedyn.files import cache_root

#: bump when the cached content or its meaning changes
CACHE_FORMAT = 2


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Modes and residual flexibility seen from the load DOFs and the observation rows.

    Attributes
    ----------
    omega : (m,) angular frequencies (rad/s), ascending; a rigid core mode is exactly 0.
    phi_L : (nL, m) mode shapes at the load DOFs (m / sqrt(kg)).
    G : (nL, nL) residual flexibility of the load DOFs (m/N), symmetric positive semi-definite.
    obs_q : (no, m) observation rows times the modes.
    obs_f : (no, nL) observation rows times the residual field ``Psi`` (m/N).
    shift : float
        ``s`` (rad^2/s^2) of the shifted stiffness.
    field_q, field_f : (ndof, m), (ndof, nL) or None
        Full-field maps ``T Phi`` and ``T Psi`` (only when fields were asked for).
    key : str
        Cache key.
    setup_seconds : float
        Wall time of the computation (0 when loaded from the cache); ``cached`` whether it was.
    """

    omega: np.ndarray
    phi_L: np.ndarray
    G: np.ndarray
    obs_q: np.ndarray
    obs_f: np.ndarray
    shift: float
    field_q: np.ndarray | None
    field_f: np.ndarray | None
    key: str
    setup_seconds: float = 0.0
    cached: bool = False

    @property
    def n_modes(self) -> int:
        return self.omega.shape[0]


def default_cache_dir() -> Path:
    """The ``modal`` sub-folder of :func:`ridgedyn.files.cache_root` (``$RIDGEDYN_CACHE_DIR`` or ``~/.cache/ridgedyn``)."""
    return cache_root() / "modal"


def _hash_arrays(*items) -> str:
    h = hashlib.sha256()
    for it in items:
        if sp.issparse(it):
            it = sp.csr_matrix(it)
            it.sort_indices()
            for a in (it.shape, it.indptr, it.indices, it.data):
                h.update(np.ascontiguousarray(np.asarray(a)).tobytes())
        elif isinstance(it, np.ndarray):
            h.update(str(it.dtype).encode() + str(it.shape).encode())
            h.update(np.ascontiguousarray(it).tobytes())
        else:
            h.update(repr(it).encode())
        h.update(b"|")
    return h.hexdigest()[:24]


class _ShiftedSolve:
    """``x = (K + sum_j kappa_j b_j b_j^T + s M)^-1 y`` from one sparse LU (Sherman-Morrison-Woodbury for the low rank).

    ``pivot`` is SuperLU's diagonal pivot threshold: 0 (always the diagonal) suits a positive definite
    ``K + s M``; an interior shift (``s < 0``, an indefinite matrix) takes threshold pivoting.
    """

    def __init__(self, K: sp.spmatrix, m: np.ndarray, s: float, lowrank: list, pivot: float = 0.0):
        A = sp.csc_matrix(K + s * sp.diags(m))
        self._lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=pivot,
                             options=dict(SymmetricMode=True))
        if lowrank:
            self.B = np.column_stack([b for _, b in lowrank])
            kap = np.array([k for k, _ in lowrank], float)
            self.Z = self._lu.solve(self.B)
            self.cap = np.diag(1.0 / kap) + self.B.T @ self.Z
        else:
            self.B = None

    def __call__(self, y: np.ndarray) -> np.ndarray:
        x = self._lu.solve(np.asarray(y, float))
        if self.B is None:
            return x
        return x - self.Z @ np.linalg.solve(self.cap, self.B.T @ x)


def _matvec_K(K, lowrank):
    def mv(x):
        y = K @ x
        for kap, b in lowrank:
            y = y + kap * np.outer(b, b @ x).reshape(y.shape)
        return y
    return mv


#: largest normwise backward error ``|K phi - w^2 M phi| / ((|K| + w^2 |M|) |phi|)`` of a kept mode (infinity
#: norms of the matrices), the Lanczos tolerance; and largest mass coupling ``|phi_i^T M phi_j|`` of the
#: neighbours across a spectrum slice's cut. Measured: 8.9e-14 and 1.1e-11 on the default mesh (814 modes in
#: 10 windows), 4.5e-15 on the fingertip section's (its finely graded contact band makes ``K``
#: ill-conditioned: the residual relative to ``w^2 |M phi|`` alone reaches 8e-8 there).
EIG_BACKWARD_MAX = 1e-10
#: seed of the Lanczos start vector of every spectrum window
LANCZOS_SEED = 20120501
CUT_COUPLING_MAX = 1e-8


def _bar(progress: bool, **kw):
    """A tqdm bar on stderr (a no-op one when ``progress`` is false) for a phase of the set-up."""
    from tqdm import tqdm

    return tqdm(disable=not progress, leave=False, dynamic_ncols=True, mininterval=0.0, **kw)   # a few updates: draw each


#: loads (right-hand sides) per sparse solve of the residual flexibility: a step of its progress bar. SuperLU's
#: multi-RHS solve runs blocked BLAS, so the result differs from a one-call solve in the last bit or two (measured
#: 5e-16 relative); it does not depend on whether a bar is shown.
RHS_BLOCK = 128


def solve_columns(solve, B: sp.spmatrix, progress: bool = False) -> np.ndarray:
    """``solve(B)`` (n, nL) for a sparse ``B`` (n, nL), :data:`RHS_BLOCK` columns at a time (dense, Fortran order,
    as SuperLU takes them), with a progress bar over the loads when ``progress``."""
    B = sp.csc_matrix(B)
    X = np.empty(B.shape)
    with _bar(progress, total=B.shape[1], desc="residual flexibility", unit="load") as bar:
        for j in range(0, B.shape[1], RHS_BLOCK):
            cols = slice(j, min(j + RHS_BLOCK, B.shape[1]))
            X[:, cols] = solve(B[:, cols].toarray(order="F"))
            bar.update(cols.stop - cols.start)
    return X


def modes_below(K: sp.spmatrix, m: np.ndarray, cutoff_hz: float, shift: float = 0.0, lowrank: list | None = None,
                solve: _ShiftedSolve | None = None, slice_modes: int = 100, max_modes: int = 4000,
                progress: bool = False):
    """Every mode with frequency <= ``cutoff_hz``: ``(omega (m,), Phi (n, m))``, mass-normalised.

    Spectrum slicing by shift-invert Lanczos: each window asks :func:`scipy.sparse.linalg.eigsh` for the
    ``slice_modes`` eigenvalues ``w^2`` nearest a shift ``sigma`` (one sparse LU of ``K - sigma M``; the
    first window about ``-shift``, from ``solve`` when given). The ``k`` nearest eigenvalues contain every
    one strictly within ``r = max |w^2 - sigma|`` of it, so a window accounts for the spectrum up to
    ``sigma + r``; its modes are kept up to a cut placed in the widest relative gap of its top fifth (so
    that no nearly repeated pair is split between two windows), and the next window is centred, from the
    density just seen, so that it reaches below that cut (re-centred if it does not). A Lanczos solve costs
    about ``n k^2``, so windows of ``k`` modes cost ``m / k`` times less than one solve for all ``m``.

    Every kept mode's backward error is checked (``EIG_BACKWARD_MAX``), and the mass coupling of the neighbours
    across each cut (``CUT_COUPLING_MAX``): a failure raises ``RuntimeError`` rather than return a wrong basis.
    ``progress``: a bar on stderr of the frequency (Hz) up to which the windows have accounted for the spectrum.
    """
    lowrank = lowrank or []
    n = K.shape[0]
    mv = _matvec_K(K, lowrank)
    A = spla.LinearOperator((n, n), matvec=mv, matmat=mv, dtype=float) if lowrank else sp.csr_matrix(K)
    Mop = sp.diags(m)
    wc2 = (2 * np.pi * cutoff_hz) ** 2
    kmax = n - 2
    k = min(slice_modes, kmax)
    sigma, lower = -shift, -np.inf
    solve = solve or _ShiftedSolve(K, m, shift, lowrank)
    # a seeded Lanczos start (ARPACK's default is a fresh random vector): the same input gives the same basis, bit
    # for bit, run after run
    start = np.random.default_rng(LANCZOS_SEED).standard_normal(n)
    vals, vecs = [], []
    with _bar(progress, total=round(cutoff_hz), desc=f"modes below {cutoff_hz:g} Hz", unit="Hz") as bar:

        def reached(w2_top):
            bar.update(max(0, min(round(np.sqrt(max(w2_top, 0.0)) / (2 * np.pi)), bar.total) - bar.n))

        for _ in range(10 * max_modes // max(k, 1) + 10):
            op = spla.LinearOperator((n, n), matvec=solve, dtype=float)
            w2, v = spla.eigsh(A, k=k, M=Mop, sigma=sigma, which="LM", OPinv=op, tol=1e-10, v0=start)
            order = np.argsort(w2)
            w2, v = w2[order], v[:, order]
            r = np.abs(w2 - sigma).max()
            if np.isfinite(lower) and sigma - r > lower:  # the window does not reach down to the last cut
                sigma = lower + 0.5 * (sigma - lower)
                solve = _ShiftedSolve(K, m, -sigma, lowrank, pivot=0.1)
                continue
            done = sigma + r > wc2 or k >= kmax
            if done:
                cut = wc2 * (1 + 1e-12) if sigma + r > wc2 else np.inf
            else:
                j = np.flatnonzero(w2[:-1] >= sigma + 0.6 * r)  # pairs in the window's top fifth
                if j.size:
                    gaps = (w2[j + 1] - w2[j]) / np.maximum(np.abs(w2[j + 1]), 1e-30)
                    jj = j[np.argmax(gaps)]
                    cut = 0.5 * (w2[jj] + w2[jj + 1])
                else:                                      # a lopsided window: all it accounts for
                    cut = sigma + r * (1 - 1e-9)
            take = (w2 >= lower) & (w2 < cut)
            vals.append(w2[take])
            vecs.append(v[:, take])
            if sum(x.size for x in vals) > max_modes:
                raise RuntimeError(f"more than {max_modes} modes below {cutoff_hz:g} Hz: lower dynamic.modal_cutoff "
                                   "or coarsen the mesh")
            if done:
                reached(wc2)
                break
            reached(cut)
            lo = max(sigma - r, w2.min())                  # the part of the window the spectrum fills
            half = 0.5 * (sigma + r - lo)
            lower = cut
            sigma = lower + 0.85 * half
            solve = _ShiftedSolve(K, m, -sigma, lowrank, pivot=0.1)
        else:  # pragma: no cover - the windows always advance
            raise RuntimeError("spectrum slicing did not reach the cutoff")
    w2 = np.concatenate(vals)
    v = np.concatenate(vecs, axis=1)
    # rigid modes come out at ~1e-10 of the spectrum: exactly zero
    w2 = np.where(np.abs(w2) < 1e-9 * max(wc2, 1.0), 0.0, w2)
    if np.any(w2 < 0):
        raise RuntimeError("negative eigenvalue: the stiffness is not positive semi-definite")  # pragma: no cover
    v = v / np.sqrt(np.einsum("ik,i,ik->k", v, m, v))
    knorm = spla.norm(sp.csr_matrix(K), np.inf) + sum(k * np.abs(b).max() * np.abs(b).sum() for k, b in lowrank)
    _check_modes(mv, m, w2, v, knorm, vals)
    return np.sqrt(w2), v


def _check_modes(mv, m, w2, v, knorm, vals):
    """Raise if a mode's backward error, or the mass coupling of two modes either side of a window's cut, is
    too large; ``knorm`` is the stiffness's infinity norm (N/m)."""
    res = mv(v) - (m[:, None] * v) * w2
    eta = np.linalg.norm(res, axis=0) / ((knorm + w2 * m.max()) * np.linalg.norm(v, axis=0))
    if eta.max() > EIG_BACKWARD_MAX:
        raise RuntimeError(f"modal basis: a mode's backward error is {eta.max():.1e} (at most "
                           f"{EIG_BACKWARD_MAX:g}); the eigen-solve did not converge")
    ends = np.cumsum([x.size for x in vals])[:-1]
    for e in ends:
        a, b = v[:, max(e - 6, 0):e], v[:, e:e + 6]
        c = np.abs(a.T @ (m[:, None] * b)).max() if a.size and b.size else 0.0
        if c > CUT_COUPLING_MAX:
            raise RuntimeError(f"modal basis: modes either side of a spectrum slice are not mass-orthogonal "
                               f"({c:.1e}, at most {CUT_COUPLING_MAX:g})")


def build_basis(K: sp.spmatrix, m: np.ndarray, T: sp.spmatrix, load: np.ndarray, obs: sp.spmatrix,
                cutoff_hz: float, *, shift: float = 0.0, lowrank: list | None = None, fields: bool = False,
                cache_dir: str | Path | None = None, version: str = "", progress: bool = False) -> ModalBasis:
    """Modal basis of ``(T^T K T, T^T M T)`` with residual flexibility at ``load``, cached on disk.

    Parameters
    ----------
    K : sparse (ndof, ndof) stiffness (N/m) of the whole mesh.
    m : (na,) lumped masses (kg) of the active DOFs (``T^T diag(m_lumped) T``, plus the rigid core's own
        mass on its column in force mode).
    T : sparse (ndof, na) reduction to the active DOFs (0/1 entries, disjoint columns).
    load : int (nL,) active-DOF indices that carry loads (contact candidates, core), or sparse (na, nL)
        load vectors ``B_L`` (a column per load: a unit vector, or e.g. a fluid layer's volume vector).
    obs : sparse (no, na) observation rows acting on the active displacement.
    cutoff_hz : float, Hz.
    shift : float
        ``s`` (rad^2/s^2) for the residual flexibility and the Lanczos shift (0 with a clamped base).
    lowrank : list of (kappa, b) with b (na,), optional
        Extra stiffness ``kappa b b^T`` (N/m) on the active DOFs.
    fields : bool
        Also keep the full-field maps.
    cache_dir : path or None
        None: no cache; else read/write ``<cache_dir>/<key>.npz``.
    progress : bool
        Progress bars on stderr while the modes and the residual flexibility are computed (not when cached).
    """
    import time

    lowrank = [(float(k), np.asarray(b, float)) for k, b in (lowrank or [])]
    T = sp.csr_matrix(T)
    Ka = sp.csr_matrix(T.T @ sp.csr_matrix(K) @ T)
    ma = np.asarray(m, float)
    na = Ka.shape[0]
    if sp.issparse(load):
        load = sp.csr_matrix(load, dtype=float)
    else:
        idx = np.asarray(load, np.int64)
        load = sp.csr_matrix((np.ones(idx.size), (idx, np.arange(idx.size))), shape=(na, idx.size))
    obs = sp.csr_matrix(obs)
    key = _hash_arrays(CACHE_FORMAT, version, Ka, ma, T, load, obs, float(cutoff_hz), float(shift), bool(fields),
                       *[x for kb in lowrank for x in (kb[0], kb[1])])
    path = Path(cache_dir) / f"{key}.npz" if cache_dir is not None else None
    if path is not None and path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
            return ModalBasis(d["omega"], d["phi_L"], d["G"], d["obs_q"], d["obs_f"], float(d["shift"]),
                              d["field_q"] if fields else None, d["field_f"] if fields else None, key, 0.0, True)
        except (OSError, ValueError, KeyError):
            pass  # unreadable cache entry: recompute and overwrite
    t0 = time.perf_counter()
    solve = _ShiftedSolve(Ka, ma, shift, lowrank)
    omega, Phi = modes_below(Ka, ma, cutoff_hz, shift, lowrank, solve, progress=progress)
    B = load
    X = solve_columns(solve, B, progress)          # K_s^-1 B_L, (na, nL)
    inv = 1.0 / (omega ** 2 + shift)
    phi_L = np.asarray(B.T @ Phi)
    G = np.asarray(B.T @ X) - (phi_L * inv) @ phi_L.T
    G = 0.5 * (G + G.T)
    obs_q = np.asarray(obs @ Phi)
    obs_f = np.asarray(obs @ X) - (obs_q * inv) @ phi_L.T
    field_q = field_f = None
    if fields:
        field_q = np.asarray(T @ Phi)
        field_f = np.asarray(T @ (X - (Phi * inv) @ phi_L.T))
    basis = ModalBasis(omega, phi_L, G, obs_q, obs_f, float(shift), field_q, field_f, key,
                       time.perf_counter() - t0, False)
    if path is not None:
        from ridgedyn.files import atomic_write

        path.parent.mkdir(parents=True, exist_ok=True)
        payload = dict(omega=omega, phi_L=phi_L, G=G, obs_q=obs_q, obs_f=obs_f, shift=np.array(shift))
        if fields:
            payload.update(field_q=field_q, field_f=field_f)

        def _w(p):
            with open(p, "wb") as fh:
                np.savez(fh, **payload)

        atomic_write(path, _w)
    return basis
