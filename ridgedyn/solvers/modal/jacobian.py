"""Rows of the active-set Jacobian of the modal contact solve, and their scales.

The solve (:mod:`ridgedyn.solvers.modal.contact`) writes the contact conditions of ``n`` candidate nodes as the
Alart-Curnier equations ``R(f) = 0`` in the forces ``f = (Ft_1..Ft_n, Fn_1..Fn_n)``, each row scaled by
``1 / diag W`` so that residuals are in newtons. Its generalised Jacobian depends only on the contact pattern and two
slopes: a touching node's normal row and a sticking node's tangential row are rows of the step operator ``W``, the
others rows of the identity (a slipping node's tangential row with the friction limit's slope ``d tau / d Fn``).

With Coulomb's law in the surface's frame (``contact.frame = 'surface'``, ``tilt``) the conditions hold on the
components ``T = b Ft - a Fn`` and ``N = a Ft + b Fn`` of each node's force on the surface's tangent and normal,
``(a, b) = (g, 1) / sqrt(1 + g^2)`` with ``g = -z'``
(:func:`ridgedyn.physics.contact.frame_coefficients`): a separated node's normal row is ``a e_t + b e_n``
and a non-sticking node's tangential row ``(b - s a) e_t - (a + s b) e_n`` (``s`` the signed friction-limit slope),
two-entry rows still; the rows of ``W`` are those of the small-slope law. At ``g = 0`` they are its rows exactly.
"""
from __future__ import annotations

import jax.numpy as jnp

from ridgedyn.physics.contact import frame_coefficients


def sparse_coefficients(slope, zslope, tilt: bool):
    """The two entries ``(on e_t, on e_n)`` of each node's identity-type rows: ``(pt, qt)`` of the tangential row of a
    non-sticking node and ``(pn, qn)`` of the normal row of a separated one, (n,) each. Small-slope law (``tilt``
    False): ``(1, -slope)`` and ``(0, 1)``; surface frame: see the module docstring."""
    if not tilt:
        return 1.0, -slope, 0.0, 1.0
    a, b = frame_coefficients(zslope)
    return b - slope * a, -(a + slope * b), a, b


def jacobian_rows(W, rt, rn, idx, stick, active, slope, zslope, tilt: bool = False):
    """Rows ``idx`` (r,) of the active-set Jacobian (r, 2n) of the pattern ``(stick, active)`` (bool (n,)).

    Row ``i < n`` is node ``i``'s tangential row, ``n + i`` its normal row. ``slope`` (n,): ``d tau / d Fn``
    times the slip direction of the slipping nodes (0 elsewhere); ``zslope`` (n,) the surface slope ``z'``
    under each node (the gap ``Y - z(x - s) - y`` of a touching node moves by ``-z' dx - dy``); ``tilt``: the law
    in the surface's frame (module docstring), whose separated rows need ``zslope`` of every node.
    """
    n = stick.shape[0]
    i, tang = idx % n, idx < n
    sg = jnp.concatenate([jnp.ones(n), -jnp.ones(n)])   # z = (Ft, Fn) -> W acts on (Ft, -Fn)
    cols = jnp.arange(2 * n)[None, :]
    e_t, e_n = (cols == i[:, None]).astype(W.dtype), (cols == (n + i)[:, None]).astype(W.dtype)
    Wt = rt[i, None] * W[i] * sg
    Wn = -rn[i, None] * (W[n + i] + zslope[i, None] * W[i]) * sg
    if not tilt:
        return jnp.where(tang[:, None], jnp.where(stick[i, None], Wt, e_t - slope[i, None] * e_n),
                         jnp.where(active[i, None], Wn, e_n))
    pt, qt, pn, qn = (c[i, None] for c in sparse_coefficients(slope, zslope, True))
    return jnp.where(tang[:, None], jnp.where(stick[i, None], Wt, pt * e_t + qt * e_n),
                     jnp.where(active[i, None], Wn, pn * e_t + qn * e_n))


def row_scales(W):
    """The residual scales ``r = 1 / diag W`` of the tangential and normal rows, ``(rt, rn)`` (n,) each (N/m). A held
    DOF (a zero row of ``W``: a side wall's node, an empty slot) gets a unit scale: its friction limit is 0."""
    n = W.shape[0] // 2
    d = jnp.diag(W)
    d = jnp.where(d > 0, d, 1.0)
    return 1.0 / d[:n], 1.0 / d[n:]
