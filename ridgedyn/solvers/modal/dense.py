"""Small dense linear algebra for the contact solve, written in plain XLA operations.

Why not ``jnp.linalg``: on the CPU backend a LAPACK custom call anywhere inside the Newton loop, even
in a branch that is not taken, makes XLA give the carried inverse (2n, 2n) a column-major layout there
and convert it back on every iteration. On the default mesh (2n = 200) that conversion cost about
70 us per Newton iteration against 4 us for the iteration's own product (2026-12-17, measured on this
2-core machine with ``process_time``). The routines below use only element-wise operations, dots and
loops, so the carried matrix keeps one layout and a branch that does not run costs nothing.

:func:`when` is the branch: a loop of zero or one trip, whose carry XLA updates in place (a
``lax.cond`` returning the matrix copies it on every call, taken or not).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp


def when(pred, fn, x):
    """``fn(x)`` if ``pred`` else ``x`` (``x`` any pytree), as a loop of zero or one trip."""
    return jax.lax.while_loop(lambda c: c[0], lambda c: (jnp.zeros((), bool), fn(c[1])), (jnp.asarray(pred), x))[1]


def gauss_jordan_solve(A, B):
    """``A^-1 B`` by Gauss-Jordan elimination with partial pivoting.

    Parameters
    ----------
    A : (k, k) array, non-singular.
    B : (k, p) array.

    Returns
    -------
    (k, p) array. Cost ``k^2 (k + p)`` multiply-adds in ``k`` rank-one updates; stable as LU with
    partial pivoting. A singular ``A`` gives non-finite entries (callers check their residual).
    """
    k = A.shape[0]
    M = jnp.concatenate([A, B], axis=1)
    rows = jnp.arange(k)

    def pivot(j, M):
        p = jnp.argmax(jnp.where(rows >= j, jnp.abs(M[:, j]), -1.0))
        rj, rp = M[j], M[p]
        M = M.at[j].set(rp).at[p].set(rj)
        row = M[j] / M[j, j]
        M = M - jnp.outer(M[:, j], row)
        return M.at[j].set(row)

    return jax.lax.fori_loop(0, k, pivot, M)[:, k:]


def inverse(A):
    """``A^-1`` (k, k) by :func:`gauss_jordan_solve`."""
    return gauss_jordan_solve(A, jnp.eye(A.shape[0], dtype=A.dtype))


def small_solve(A, B):
    """``A^-1 B`` for a small ``A`` (k, k) and a wide ``B`` (k, p), as :func:`inverse` of ``A`` times ``B``.

    The elimination's ``k`` sequential steps then update ``k x 2k`` entries each, not ``k x (k + p)``, and ``B``
    is read once, by one product. This is the capacitance solve of a Woodbury block (``k`` = 8, ``p`` the
    unknowns): on the ``fingertip`` preset (``p`` = 860) it ran about 800 of a step's 2700 operations,
    ``benchmarks/profile_modal_step.py``.
    """
    return inverse(A) @ B
