"""The carried inverse of the contact Jacobian, kept up to date when some of its rows change (Woodbury).

The modal contact solve (:mod:`ridgedyn.solvers.modal.contact`) carries the explicit inverse ``J^-1`` (2n, 2n) of
its active-set Jacobian from iteration to iteration and from step to step. When rows of ``J`` change, the inverse is
brought up to date by the Woodbury formula, :data:`MAX_RANK` rows a block: :func:`fold_rows` for rows changed by a
known difference, :func:`replace_rows` for rows replaced outright (which needs no product with the inverse where the
new rows are rows of the identity). :func:`newton_step` applies it. Everything runs in the inverse's precision
(single or double), in plain XLA operations (:mod:`ridgedyn.solvers.modal.dense` says why not LAPACK).
"""
from __future__ import annotations

import jax.numpy as jnp

from ridgedyn.solvers.modal import dense

#: changed Jacobian rows are folded into the carried inverse this many at a time (Woodbury)
MAX_RANK = 8


def fold_rows(Ji, D, idx):
    """The inverse after rows ``idx`` (r,) of the Jacobian change by ``D`` (r, 2n) (Woodbury), in ``Ji``'s precision.

    ``J1 = J0 + E D`` with ``E`` the columns ``idx`` of the identity:
    ``J1^-1 = J0^-1 - J0^-1 E (I + D J0^-1 E)^-1 D J0^-1``; ``Ji`` (2n, 2n) is ``J0^-1``. A zero row of ``D``
    leaves the inverse as it is (a padded block).

    The rank-``r`` correction is summed as ``r`` outer products in one element-wise pass over ``Ji`` rather than
    as a ``(2n, r) @ (r, 2n)`` product: XLA's CPU matrix product is slow for so thin an inner dimension (rank 8,
    2n = 1720, single precision: 1.45 against 5.35 ms a fold, ``benchmarks/bench_contact_inverse.py``).
    """
    D = D.astype(Ji.dtype)
    return replace_rows(Ji, D @ Ji, idx)   # V = D J0^-1: the rows' change, J0^-1 the exact inverse of J0


def subtract_outer(A, C, X):
    """``A - C X`` for a thin ``C`` (m, r), ``X`` (r, m), as ``r`` outer products in one element-wise pass over ``A``
    (see :func:`fold_rows` for why not a matrix product)."""
    return A - sum(C[:, k, None] * X[k][None, :] for k in range(C.shape[1]))


def replace_rows(Ji, V, idx):
    """The inverse after rows ``idx`` (r,) of the matrix are *replaced* by rows whose products with ``Ji`` are ``V + E^T``.

    ``V`` (r, 2n) is ``new_rows @ Ji - E^T`` (``E`` the columns ``idx`` of the identity). Taking the old rows to be
    those of ``Ji^-1`` exactly (``E^T Ji^-1 Ji = E^T``), this is :func:`fold_rows` with ``D = new_rows - E^T Ji^-1``:
    the result is the exact inverse of ``Ji^-1`` with those rows replaced, whatever the carried inverse's own error
    (a single-precision one), and ``V`` needs no product with ``Ji`` where a new row is a row of the identity or a
    combination of two (a node released: its row is ``e_t - slope e_n`` or ``e_n``), only a gather of ``Ji``'s rows.
    A zero row of ``V`` is a padded block row.
    """
    V = V.astype(Ji.dtype)
    X = dense.small_solve(jnp.eye(idx.shape[0], dtype=Ji.dtype) + V[:, idx], V)
    return subtract_outer(Ji, Ji[:, idx], X)


def newton_step(Ji, R):
    """``J^-1 R`` in the carried inverse's precision, returned in the residual's."""
    return (Ji @ R.astype(Ji.dtype)).astype(R.dtype)
