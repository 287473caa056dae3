"""Frictional contact of the candidate nodes on the small dense step operator (active-set Newton).

At the end of a step the candidate nodes' displacements are affine in their contact forces,

    u = u_free + W f,       f = (Ft_1..Ft_n, -Fn_1..-Fn_n),   u = (ux_1..ux_n, uy_1..uy_n),

``W`` (2n, 2n) symmetric positive definite (modal step response plus residual flexibility, a
Delassus operator). The conditions are those of the explicit solver's kinematic corrector, at the
position level, so that a sticking node keeps its surface material point exactly:

* gap ``g = y_s(x) - y >= 0``, ``Fn >= 0``, ``g Fn = 0`` with ``y_s(x) = Y - z(x - s)``;
* slip ``d = x - x_prev - (s1 - s0)`` relative to the surface, limit ``tau = mu L(Fn)``
  (``L`` the pressure law of :class:`ridgedyn.physics.contact.FrictionLaw`, ``mu = mu_s`` for a node not
  slipping in the previous step, ``mu(v)`` at its previous slip rate otherwise):
  ``|Ft| <= tau``, ``d = 0`` if ``|Ft| < tau``, else ``Ft = -tau sign(d)``.

Written as the Alart-Curnier equations ``R(f) = 0``,

    Rn = Fn - max(0, Fn - rn g),      Rt = Ft - clip(Ft - rt d, -tau, tau),

with ``r = 1 / diag W`` (residuals in newtons). They are solved by an active-set (generalised)
Newton iteration. Its Jacobian depends on the contact pattern and on two slopes: rows of touching
nodes (normal) and sticking nodes (tangential) are rows of ``W`` (a touching node's normal row
also carries the surface slope ``z'`` at its abscissa, since its gap moves with its tangential
displacement), the others identity rows, and the friction limit of a slipping node enters through
its slope ``d tau / d Fn`` (``mu`` for Coulomb). The LU factors are carried from iteration to
iteration *and from step to step*, and refactorised (one dense LU of size 2n, vectorised over all
nodes) only when a node changes state, or when a stale factor stops contracting the residual
(a chord iteration: the answer never depends on which factor is used). Every other iteration
costs one triangular solve and one product with ``W``. On a fixed pattern with Coulomb friction,
on a piecewise-linear profile, the update is exact, so the residual drops to round-off in one
iteration once the pattern is found.
"""
from __future__ import annotations

import jax
import jax.numpy as jnp
from jax.scipy.linalg import lu_factor, lu_solve

from ridgedyn.physics.contact import SEPARATED, SLIP, STICK, FrictionLaw


def jacobian(W, rt, rn, active, stick, slope, zslope=None):
    """Active-set Jacobian (2n, 2n) of the pattern ``(active, stick)`` (bool (n,) each).

    ``slope`` (n,): ``d tau / d Fn`` times the slip direction of the slipping nodes (0 elsewhere).
    ``zslope`` (n,): the surface slope ``z'`` under each node (default 0: a flat surface); the gap
    ``Y - z(x - s) - y`` of a touching node moves by ``-z' dx - dy``.
    """
    n = active.shape[0]
    eye = jnp.eye(n)
    Wxx, Wxy, Wyx, Wyy = W[:n, :n], W[:n, n:], W[n:, :n], W[n:, n:]
    zs = jnp.zeros(n) if zslope is None else zslope
    Jt = jnp.where(stick[:, None], jnp.concatenate([rt[:, None] * Wxx, -rt[:, None] * Wxy], 1),
                   jnp.concatenate([eye, -slope[:, None] * eye], 1))
    Jn = jnp.where(active[:, None],
                   jnp.concatenate([-rn[:, None] * (Wyx + zs[:, None] * Wxx), rn[:, None] * (Wyy + zs[:, None] * Wxy)], 1),
                   jnp.concatenate([jnp.zeros((n, n)), eye], 1))
    return jnp.concatenate([Jt, Jn], 0)


def initial_factor(W):
    """LU factors and pattern of the all-separated Jacobian (the identity) for a start state."""
    n = W.shape[0] // 2
    lu, piv = lu_factor(jnp.eye(2 * n))
    return lu, piv, jnp.zeros(3 * n, bool), jnp.zeros(2 * n)


#: a stale Jacobian is kept while each iteration shrinks the residual at least this much
STALE_CONTRACTION = 0.05


def _load_slope(law: FrictionLaw, fn):
    """``dL/dFn`` of the pressure law (1 for Coulomb)."""
    if law.pressure_exponent == 1.0:
        return jnp.ones_like(fn)
    f0 = law.reference_force
    m = law.pressure_exponent
    return m * jnp.power(jnp.maximum(fn, 1e-12 * f0) / f0, m - 1.0)


def solve(W, u_free, X0, Y0, x_prev, level, shift, dshift, height, law: FrictionLaw, mu, ft0, fn0,
          factor, tol: float, max_iter: int):
    """Solve the step's contact problem.

    Parameters
    ----------
    W : (2n, 2n) step operator (m/N); ``u_free`` (2n,) displacements without contact forces (m).
    X0, Y0 : (n,) reference positions (m); ``x_prev`` (n,) abscissae at the step start (m).
    level, shift, dshift : float
        ``Y(t1)``, ``s(t1)``, ``s(t1) - s(t0)`` (m).
    height : callable, the surface profile ``z(xi)``.
    law : FrictionLaw; ``mu`` (n,) the friction coefficient of each node in this step.
    ft0, fn0 : (n,) start forces (N): the previous step's (warm start).
    factor : (lu (2n, 2n), piv (2n,), pattern (3n,) bool, slopes (2n,))
        LU factors of the Jacobian of ``pattern`` (``stick``, ``active``, slip direction) and of the
        friction-limit and surface slopes ``slopes``, carried between steps.
    tol : float
        Stop when ``max |R| <= tol * max(sum Fn, tiny)`` (N).
    max_iter : int

    Returns
    -------
    ft, fn : (n,) forces (N); ``ux, uy`` (n,) final displacements (m);
    state : int (n,) SEPARATED / STICK / SLIP; ``resid`` max |R| (N); ``iters`` Newton iterations;
    ``n_lu`` LU factorisations among them; ``factor`` for the next step.
    """
    n = X0.shape[0]
    dW = jnp.diag(W)
    rt, rn = 1.0 / dW[:n], 1.0 / dW[n:]

    def parts(z):
        ft, fn = z[:n], z[n:]
        u = u_free + W @ jnp.concatenate([ft, -fn])
        x, y = X0 + u[:n], Y0 + u[n:]
        z, zs = jax.jvp(height, (x - shift,), (jnp.ones(n),))   # height and slope (elementwise profile)
        gap = level - z - y
        d = x - x_prev - dshift
        an = fn - rn * gap
        active = an > 0
        tau = jnp.where(active, mu * law.load_term(jnp.maximum(fn, 0.0)), 0.0)
        at = ft - rt * d
        stick = active & (jnp.abs(at) <= tau)
        R = jnp.concatenate([ft - jnp.clip(at, -tau, tau), fn - jnp.maximum(an, 0.0)])
        slope = jnp.where(active & ~stick, jnp.sign(at) * mu * _load_slope(law, fn), 0.0)
        return R, active, stick, at > 0, jnp.concatenate([slope, jnp.where(active, zs, 0.0)])

    def body(carry):
        z, it, r_prev, n_lu, (R, active, stick, pos, slope), (lu, piv, pat, slope0) = carry
        r = jnp.max(jnp.abs(R))
        new_pat = jnp.concatenate([stick, active, pos & active & ~stick])
        same = jnp.all(new_pat == pat) & jnp.all(jnp.abs(slope - slope0) <= 1e-3 * jnp.abs(slope0) + 1e-300)
        # a stale factor (another pattern or slopes) still serves as a chord-method Jacobian while it
        # contracts the residual fast; it is refreshed once it does not (the answer never depends on which is used)
        keep = same | (r <= STALE_CONTRACTION * r_prev)
        lu, piv, pat, slope_f = jax.lax.cond(
            keep, lambda: (lu, piv, pat, slope0),
            lambda: (*lu_factor(jacobian(W, rt, rn, active, stick, slope[:n], slope[n:])), new_pat, slope))
        z = z - lu_solve((lu, piv), R)
        return z, it + 1, r, n_lu + (~keep).astype(jnp.int32), parts(z), (lu, piv, pat, slope_f)

    def cond(carry):
        z, it, _, _, p, _ = carry
        return (it < max_iter) & (jnp.max(jnp.abs(p[0])) > tol * jnp.maximum(jnp.sum(jnp.abs(z[n:])), 1e-30))

    z0 = jnp.concatenate([ft0, fn0])
    z, iters, _, n_lu, (R, active, stick, _, _), factor = jax.lax.while_loop(
        cond, body, (z0, jnp.asarray(0), jnp.asarray(jnp.inf), jnp.asarray(0, jnp.int32), parts(z0), factor))
    resid = jnp.max(jnp.abs(R))
    state = jnp.where(active, jnp.where(stick, STICK, SLIP), SEPARATED).astype(jnp.int32)
    fn = jnp.where(active, z[n:], 0.0)
    ft = jnp.where(active, z[:n], 0.0)
    u = u_free + W @ jnp.concatenate([ft, -fn])
    return ft, fn, u[:n], u[n:], state, resid, iters, n_lu, factor
