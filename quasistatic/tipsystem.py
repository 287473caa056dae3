"""The tip system: how the skin responds at its ridge apexes, condensed or full.

Every solver step of the cascade asks the same question: given, for each tip,
how its x and y DOFs are loaded, what are the tip displacements and forces?
Each tip DOF is in one of three states (codes of :data:`HELD`, :data:`RELATION`,
:data:`FREE`):

``HELD``
    displacement prescribed at a target ``t``, either through a stiff spring
    (``f = k (t - u)``, the thesis's ``kstiff``) or as an exact constraint;
``RELATION`` (x DOF only)
    the tangential force is tied to the normal one, ``f_x = c f_y``
    (``c = 0``: released, the thesis's ``noslipstate = 0``;
    ``c = -sign * mu_k``: kinetic Coulomb friction);
``FREE``
    no load (a tip out of contact).

``f`` is always the force (N) the surface applies to the skin at the DOF,
equal to ``(K u)`` there (no other loads act on the skin).

Two backends give the same answer:

``condensed``
    ``S = K_tt - K_ti K_ii^-1 K_it`` (one sparse factorisation,
    :func:`ridgedyn.fem.assembly.condense`), then each solve is a dense
    ``(2n, 2n)`` system.
``full``
    every solve assembles and factorises the whole sparse system with the
    springs (or constraints) added, as the thesis's COMSOL loop did.

With ``contact.patch_halfwidth > 0`` each tip is a rigid patch: every top node
within the half-width moves with the apex (translation), through a sparse
transformation ``u = T u_r`` applied before condensing; the tip force is then
the resultant on the patch.

DOF ordering of the small system: ``[x_0, y_0, x_1, y_1, ...]``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ridgedyn.fem.assembly import condense

HELD, RELATION, FREE = 0, 1, 2


def patch_transformation(ndof: int, tips: np.ndarray, patches: list) -> tuple[sp.csr_matrix, np.ndarray]:
    """Sparse tie of each patch's DOFs to its apex DOFs.

    Parameters
    ----------
    ndof : int
    tips : int array (n, 2)
        Apex (x, y) DOFs.
    patches : list of int arrays (n_k, 2)
        (x, y) DOFs of the nodes of each patch (the apex may be among them).

    Returns
    -------
    T : csr_matrix (ndof, n_reduced)
        ``u_full = T @ u_reduced``; every entry is 0 or 1.
    index : int array (ndof,)
        Reduced index of each kept DOF, -1 for the tied (eliminated) ones.
    """
    tied = {}
    for (tx, ty), patch in zip(tips, patches):
        for px, py in np.asarray(patch).reshape(-1, 2):
            if px != tx:
                tied[int(px)] = int(tx)
            if py != ty:
                tied[int(py)] = int(ty)
    keep = np.array([d for d in range(ndof) if d not in tied], dtype=np.int64)
    index = -np.ones(ndof, dtype=np.int64)
    index[keep] = np.arange(keep.size)
    rows = np.arange(ndof)
    cols = np.array([index[tied.get(d, d)] for d in range(ndof)])
    T = sp.csr_matrix((np.ones(ndof), (rows, cols)), shape=(ndof, keep.size))
    return T, index


@dataclass(frozen=True, eq=False)
class TipSystem:
    """Tip response of the skin, ready for repeated solves.

    Attributes
    ----------
    S : ndarray (2n, 2n)
        Condensed stiffness on the tips (N/m), ``[x_0, y_0, ...]`` order.
    backend : {"condensed", "full"}
    tip_load : {"spring", "constraint"}
    spring_stiffness : float
        kstiff (N/m).
    K : csr_matrix
        Stiffness of the (patch-tied) model on its non-base DOFs (full backend).
    tip_dofs : int array (2n,)
        Indices of the tip DOFs within ``K`` (full backend).
    """

    S: np.ndarray
    backend: str
    tip_load: str
    spring_stiffness: float
    K: sp.csr_matrix | None = None
    tip_dofs: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.S.shape[0] // 2

    @property
    def spring_share(self) -> float:
        """The contact spring's share of the held tips' compliance: ``max(diag S) / spring_stiffness``.

        A held tip, loaded through the spring, moves about ``1 / (1 + spring_share)`` of its
        prescribed displacement (0 with ``tip_load = "constraint"``, which imposes it exactly).
        """
        if self.tip_load != "spring":
            return 0.0
        return float(np.abs(np.diag(self.S)).max() / self.spring_stiffness)

    def solve(self, target: np.ndarray, state: np.ndarray, c: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """Tip displacements and forces for one loading state.

        Parameters
        ----------
        target : ndarray (n, 2)
            Prescribed (x, y) displacement (m) of the HELD DOFs (ignored elsewhere).
        state : int array (n, 2)
            HELD, RELATION (x column only) or FREE per DOF.
        c : ndarray (n,), optional
            Force ratio ``f_x / f_y`` of RELATION tips (default 0: released).

        Returns
        -------
        u : ndarray (n, 2)
            Tip displacements (m).
        f : ndarray (n, 2)
            Forces (N) the surface applies to the tips.
        """
        t = np.asarray(target, float).ravel()
        st = np.asarray(state).ravel()
        cc = np.zeros(self.n) if c is None else np.asarray(c, float)
        if np.any(st[1::2] == RELATION):
            raise ValueError("RELATION applies to x DOFs only")
        if self.backend == "condensed":
            return self._solve_condensed(t, st, cc)
        return self._solve_full(t, st, cc)

    def _solve_condensed(self, t, st, cc):
        S = self.S
        scale = np.abs(np.diag(S)).mean()
        A = S / scale  # FREE rows: f = S u = 0 (row-scaled)
        rel = np.nonzero(st == RELATION)[0]
        if rel.size:
            A[rel] = (S[rel] - cc[rel // 2, None] * S[rel + 1]) / scale
        held = np.nonzero(st == HELD)[0]
        if self.tip_load == "spring":  # f = k (t - u)  <=>  u + S u / k = t
            A[held] = S[held] / self.spring_stiffness
        else:
            A[held] = 0.0
        A[held, held] += 1.0
        b = np.where(st == HELD, t, 0.0)
        u = np.linalg.solve(A, b)
        return u.reshape(-1, 2), (S @ u).reshape(-1, 2)

    def _solve_full(self, t, st, cc):
        K = self.K
        nr = K.shape[0]
        td = self.tip_dofs
        # A = R K + D: R keeps, zeroes or combines rows; D adds springs / constraint unit diagonals
        r_rows, r_cols, r_vals = [np.arange(nr)], [np.arange(nr)], [np.ones(nr)]
        diag = np.zeros(nr)
        rhs = np.zeros(nr)
        keep_row = np.ones(nr)
        for j, d in enumerate(td):
            if st[j] == HELD:
                if self.tip_load == "spring":
                    diag[d] += self.spring_stiffness
                    rhs[d] = self.spring_stiffness * t[j]
                else:
                    keep_row[d] = 0.0
                    diag[d] = 1.0
                    rhs[d] = t[j]
            elif st[j] == RELATION and cc[j // 2] != 0.0:
                dy = td[j + 1]
                r_rows.append(np.array([d]))
                r_cols.append(np.array([dy]))
                r_vals.append(np.array([-cc[j // 2]]))
        rows, cols, vals = (np.concatenate(a) for a in (r_rows, r_cols, r_vals))
        vals = vals * keep_row[rows]
        R = sp.csr_matrix((vals, (rows, cols)), shape=(nr, nr))
        A = (R @ K + sp.diags(diag)).tocsc()
        u = spla.spsolve(A, rhs)
        f = K @ u
        return u[td].reshape(-1, 2), f[td].reshape(-1, 2)


def build_tip_system(model, backend: str = "condensed", tip_load: str = "spring",
                     spring_stiffness: float = 1e10) -> TipSystem:
    """Prepare the tip response of a :class:`ridgedyn.fem.model.SkinModel`.

    Parameters
    ----------
    model : SkinModel
        Uses ``fe.K``, ``base``, ``tips`` and ``tip_patches``.
    backend : {"condensed", "full"}
    tip_load : {"spring", "constraint"}
    spring_stiffness : float
        kstiff (N/m), > 0.
    """
    K = model.fe.K
    tips = np.asarray(model.tips)
    base = np.asarray(model.base)
    patched = any(np.asarray(p).size > 2 for p in model.tip_patches)
    if patched:
        T, index = patch_transformation(K.shape[0], tips, model.tip_patches)
        K = (T.T @ K @ T).tocsr()
        if np.any(index[base] < 0):
            raise ValueError("a tip patch reaches the fixed base")
        tips, base = index[tips], index[base]
    if backend == "condensed":
        S = condense(K, tips.ravel(), base).S
        return TipSystem(S, backend, tip_load, float(spring_stiffness))
    if backend != "full":
        raise ValueError(f"backend must be 'condensed' or 'full', got {backend!r}")
    free = np.setdiff1d(np.arange(K.shape[0]), base)
    pos = -np.ones(K.shape[0], dtype=np.int64)
    pos[free] = np.arange(free.size)
    Kf = K[free][:, free].tocsr()
    S = condense(K, tips.ravel(), base).S  # only for reference/diagnostics; solves use Kf
    return TipSystem(S, backend, tip_load, float(spring_stiffness), Kf, pos[tips.ravel()])
