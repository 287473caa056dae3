"""Rows of the active-set Jacobian of the modal contact solve, and their scales.

The solve (:mod:`ridgedyn.solvers.modal.contact`) writes the contact conditions of ``n`` candidate nodes as the
Alart-Curnier equations ``R(f) = 0`` in the forces ``f = (Ft_1..Ft_n, Fn_1..Fn_n)``, each row scaled by
``1 / diag W`` so that residuals are in newtons. Its generalised Jacobian depends only on the contact pattern and two
slopes: a touching node's normal row and a sticking node's tangential row are rows of the step operator ``W``, the
others rows of the identity (a slipping node's tangential row with the friction limit's slope ``d tau / d Fn``).
"""
from __future__ import annotations

import jax.numpy as jnp


def jacobian_rows(W, rt, rn, idx, stick, active, slope, zslope):
    """Rows ``idx`` (r,) of the active-set Jacobian (r, 2n) of the pattern ``(stick, active)`` (bool (n,)).

    Row ``i < n`` is node ``i``'s tangential row, ``n + i`` its normal row. ``slope`` (n,): ``d tau / d Fn``
    times the slip direction of the slipping nodes (0 elsewhere); ``zslope`` (n,) the surface slope ``z'``
    under each node (the gap ``Y - z(x - s) - y`` of a touching node moves by ``-z' dx - dy``).
    """
    n = stick.shape[0]
    i, tang = idx % n, idx < n
    sg = jnp.concatenate([jnp.ones(n), -jnp.ones(n)])   # z = (Ft, Fn) -> W acts on (Ft, -Fn)
    cols = jnp.arange(2 * n)[None, :]
    e_t, e_n = (cols == i[:, None]).astype(W.dtype), (cols == (n + i)[:, None]).astype(W.dtype)
    Wt = rt[i, None] * W[i] * sg
    Wn = -rn[i, None] * (W[n + i] + zslope[i, None] * W[i]) * sg
    return jnp.where(tang[:, None], jnp.where(stick[i, None], Wt, e_t - slope[i, None] * e_n),
                     jnp.where(active[i, None], Wn, e_n))


def row_scales(W):
    """The residual scales ``r = 1 / diag W`` of the tangential and normal rows, ``(rt, rn)`` (n,) each (N/m). A held
    DOF (a zero row of ``W``: a side wall's node, an empty slot) gets a unit scale: its friction limit is 0."""
    n = W.shape[0] // 2
    d = jnp.diag(W)
    d = jnp.where(d > 0, d, 1.0)
    return 1.0 / d[:n], 1.0 / d[n:]
