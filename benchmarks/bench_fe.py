"""Benchmark of the shared FE core on the default (thesis) mesh.

Prints: mesh build, P2 assembly (scikit-fem), HRZ lumping, static condensation onto the
40 tip DOFs with one sparse factorisation versus the naive path (one sparse solve, i.e.
one factorisation, per retained DOF), and the modal solve.

Run: python benchmarks/bench_fe.py
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse.linalg as spla

from ridgedyn.config import Config
from ridgedyn.fem.assembly import assemble_elasticity, condense, natural_frequencies
from ridgedyn.fem.geometry import RidgeGeometry
from ridgedyn.fem.mesh import build_mesh


def timed(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def naive_condense(K, keep, fixed):
    mask = np.ones(K.shape[0], bool)
    mask[keep] = False
    mask[fixed] = False
    inner = np.nonzero(mask)[0]
    Kii = K[inner][:, inner].tocsc()
    Kik = K[inner][:, keep]
    X = np.column_stack([spla.spsolve(Kii, Kik[:, j].toarray().ravel()) for j in range(len(keep))])
    return K[keep][:, keep].toarray() - Kik.T @ X


def main():
    cfg = Config()
    t_mesh, skin = timed(lambda: build_mesh(RidgeGeometry.from_config(cfg.geometry), cfg.mesh))
    mat = cfg.material
    t_asm, fe = timed(lambda: assemble_elasticity(skin.mesh, E=mat.youngs_modulus, nu=mat.poissons_ratio,
                                                   rho=mat.density, depth=mat.depth))
    base = fe.dofs_on("base")
    tips = fe.basis.nodal_dofs[:, skin.apex_nodes].T.ravel()
    t_fast, c = timed(lambda: condense(fe.K, tips, base))
    t_naive, S_naive = timed(lambda: naive_condense(fe.K, tips, base), repeat=1)
    err = np.abs(c.S - S_naive).max() / np.abs(c.S).max()
    free = np.setdiff1d(np.arange(fe.ndof), base)
    t_modes, f = timed(lambda: natural_frequencies(fe.K, fe.M, free, 6), repeat=1)
    print(f"default mesh: {fe.ndof} DOFs, {skin.mesh.nelements} P2 triangles, K nnz {fe.K.nnz}")
    print(f"mesh build            {t_mesh*1e3:8.1f} ms")
    print(f"P2 assembly (K, M)    {t_asm*1e3:8.1f} ms")
    print(f"condense, 1 factor.   {t_fast*1e3:8.1f} ms")
    print(f"condense, naive       {t_naive*1e3:8.1f} ms  (one spsolve per tip DOF)")
    print(f"speed-up              {t_naive/t_fast:8.1f} x   (max rel. difference {err:.1e})")
    print(f"6 modes (shift-invert){t_modes*1e3:8.1f} ms  lowest {f[0]:.1f} Hz")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_fe", "FE core")
