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
its slope ``d tau / d Fn`` (``mu`` for Coulomb). The explicit inverse ``J^-1`` (2n, 2n) is carried
from iteration to iteration *and from step to step*, so that an iteration costs two products with
a (2n, 2n) matrix (``J^-1 R`` and ``W dz``, the latter shared by the update check and the line search). When
rows change (pattern, a friction-limit slope by more than :data:`SLOPE_RTOL` relative, or a surface slope by more
than :data:`SURFACE_SLOPE_ATOL`) the inverse is updated in place by the Woodbury formula, :data:`MAX_RANK` rows at a
time; the result is accepted only if its Newton step solves the new linear system to
:data:`UPDATE_CHECK` (relative: an inexact Newton step), if need be after :data:`REFINE_STEPS` steps of
iterative refinement with the same inverse, and otherwise the Jacobian is inverted afresh (Gauss-Jordan of size
2n, :mod:`ridgedyn.solvers.modal.dense`, which says why not LAPACK). A refined inverse is carried on as it
is; later iterations whose rows do not change use it unrefined, which can cost iterations, never accuracy. The Newton iteration is exact on
every step (the answer never depends on the inverse's history, only the cost does). On a fixed
pattern with Coulomb friction on a flat profile the update is exact, so the residual drops to
round-off in one iteration once the pattern is found; on a curved one the residual depends on the
positions through the surface's height, and the iteration converges quadratically, since the profile's
slope is continuous (:mod:`ridgedyn.physics.surfaces`: at a corner of a piecewise-linear table it stalled). The inverse may be carried in single
precision (:data:`INVERSE_DTYPES`, the default): it is then a preconditioner accurate to about
``cond(J) eps32``, a fixed pattern takes one or two iterations, and the forces are those of the
double-precision inverse to the tolerance.

On a large solve (:data:`PRODUCT_BOUND_UNKNOWNS`) each iteration also runs a release cascade
(:data:`RELEASE_CASCADE`): at the Newton point of the linear model a sticking node's slip is zero by
construction, so the nodes whose *forces* there break their branch (a sticking node past its friction limit, a
touching node in tension) are released on that model, folded in, and the step is taken again, before the
iteration's one product with ``W``. A slip front that walks through a sticking patch, each released node
loading its neighbours past their limit, is then one iteration, not one per few nodes. A released node's row is
of identity type, so its Woodbury block needs no product with the inverse (:func:`replace_rows`).

Each step starts with a predictor (:data:`PREDICTOR`): one Newton step on the carried pattern's own
branch of ``R`` (every node keeps the previous step's state and slip direction), with the carried
inverse as it is. At the step's start the previous forces meet the new free motion, and the pattern
they give misclassifies nodes near the friction limit (a sticking node looks slipping until its force
has caught up); folding those rows in and out again was three quarters of the Woodbury blocks on a
summit-refined mesh. The predicted forces are taken when they lower ``|R|^2``; the iteration then
goes on from them, and starts again from the previous forces if it fails to converge from there.

The Newton step is damped by a backtracking line search on the merit ``|R|^2`` (Armijo, halving at
most :data:`LINE_SEARCH_HALVINGS` times). A full step that lowers the merit is taken as it is, so
the line search costs nothing where the plain iteration converges (the trial point's residual is
the next iteration's). Where the active set changes by hundreds of nodes in one step (refined
summits pushed out of a random surface at the start) the undamped iteration cycled between
patterns and stopped at the iteration limit; damped, it converges (``tests/test_modal_line_search.py``).
"""
from __future__ import annotations

import jax
import jax.numpy as jnp

from ridgedyn.physics.contact import SEPARATED, SLIP, STICK, FrictionLaw, surface_components
from ridgedyn.solvers.modal import dense
from ridgedyn.solvers.modal.jacobian import jacobian_rows, row_scales, sparse_coefficients
from ridgedyn.solvers.modal.woodbury import MAX_RANK, newton_step, replace_rows


def initial_factor(W, dtype=jnp.float64):
    """Inverse Jacobian, pattern and slopes of the all-separated Jacobian (the identity) for a start state.

    ``dtype`` is the precision of the carried inverse (:data:`INVERSE_DTYPES`); the solve follows it.
    """
    n = W.shape[0] // 2
    return jnp.eye(2 * n, dtype=dtype), jnp.zeros(3 * n, bool), jnp.zeros(2 * n)


#: a Woodbury update is accepted when its step solves the new Newton system to this relative accuracy (the
#: forcing term of an inexact Newton iteration: the residual is evaluated exactly, so an inverse this
#: accurate costs at most an extra iteration, never accuracy). At 1e-6 the updated inverses of the
#: fingertip's finely spaced contact band, ill-conditioned, failed it on most steps of a fine grating and
#: were inverted afresh (0.63 Gauss-Jordan inversions a step, 29 against 12-16 s for the same run);
#: from 1e-4 up none are, with 1.48 against 1.11 iterations a step and the same forces to 8 digits.
UPDATE_CHECK = 1e-3
#: a Newton step that fails :data:`UPDATE_CHECK` is first refined with the same inverse, at most this many times
#: (``dz += J_inv (R - J dz)``: one product with ``W`` and one with the inverse each), before the Jacobian is
#: inverted afresh. A carried inverse that is a contraction's worth accurate (``|I - J J_inv| < 1``) then
#: still gives an accurate step; a fresh Gauss-Jordan inversion of the fingertip's 1720 unknowns costs
#: seconds. 0 turns the refinement off.
REFINE_STEPS = 2


#: a Jacobian row is refreshed when its friction-limit slope has changed by more than this, relative
SLOPE_RTOL = 1e-3
#: ... and when its surface slope ``z'`` has changed by more than this, absolute. The slope enters a touching node's
#: normal row as ``z' W[i]`` beside ``W[n + i]``, so a stale one is a Jacobian error of about ``|dz'|`` relative: the
#: Newton step (whose residual is exact) then contracts the error by about that factor instead of solving the
#: linear system exactly, like the single-precision inverse. A relative test refreshed every row near a crest or
#: a valley of the texture (``z'`` through zero) at each crossing of a profile sample; on the fingertip preset at
#: 31.25-35 ms the absolute one took 34.4 against 40.8 ms a step (medians of 9 chunks, interleaved), with the same
#: Newton iterations (4.84-5.4 a step) and forces equal to 3e-10 N.
SURFACE_SLOPE_ATOL = 1e-2
#: a Newton step that does not lower the residual's square norm by ``ARMIJO`` times its step fraction is halved,
#: at most this many times (a damped Newton iteration on the merit ``|R|^2``)
LINE_SEARCH_HALVINGS = 6
ARMIJO = 1e-4


#: within a Newton iteration, release on its linear model the nodes whose Newton point breaks their branch by the
#: forces alone (a sticking node past its friction limit, a touching node in tension), fold them in and step again,
#: at most :data:`CASCADE_PASSES` times, before the one product with ``W`` of the iteration. A sticking patch whose
#: slip front walks through it, a few nodes an iteration, then costs one iteration, not one per few nodes
#: (the fingertip preset at 30 ms: 5.5 -> 3.2 iterations a step). Only on solves of at least
#: :data:`PRODUCT_BOUND_UNKNOWNS` unknowns (see there).
RELEASE_CASCADE = True
CASCADE_PASSES = 8
#: from this many unknowns (2n) a solve's cost is that of its dense products and Woodbury blocks, and the cascade
#: and the gathered Woodbury rows of released nodes (:func:`replace_rows`) pay; below it a step is bound by the
#: number of operations it dispatches, and they cost more than they save (the default mesh, 2n = 200: 0.92x with
#: them; the fingertip's 2M = 860 slots and the summit-refined mesh's 2n = 1640: 1.33x and 1.12x a step)
PRODUCT_BOUND_UNKNOWNS = 512


#: start each step with :func:`solve`'s predictor (a Newton step on the previous step's contact pattern)
PREDICTOR = True


#: the friction limit's slope ``dL/dFn`` enters the Jacobian capped at this (Coulomb's is 1)
SLOPE_CAP = 1.0


#: ``dynamic.modal_inverse`` -> the carried inverse's dtype. The inverse only preconditions the Newton step:
#: the residual, the line search and the convergence test are evaluated in double precision with ``W``, and a
#: Woodbury update is accepted only if its step solves the new linear system to :data:`UPDATE_CHECK`, so the
#: forces converge to the same tolerance in either precision. Single precision halves the memory traffic of
#: the ``(2n, 2n)`` inverse; it costs about 0.2-1 more iterations a step (the step is no longer exact on a
#: fixed pattern) and is still faster at every size measured (docs/theory/modal.md).
INVERSE_DTYPES = {"single": "float32", "double": "float64"}


def _load_slope(law: FrictionLaw, fn):
    """``dL/dFn`` of the pressure law (1 for Coulomb), capped at :data:`SLOPE_CAP` in the Jacobian.

    A sub-linear law's slope ``m (Fn / F0)^(m - 1)`` grows without bound as ``Fn -> 0``: at the edge of
    a contact patch the exact Newton step then overshot and cycled (a two-ridge fingertip with
    ``m = 0.6`` hit ``dynamic.modal_max_iter`` with a residual of 1 % of the load). Capped, the
    iteration is a quasi-Newton one with the exact residual, so it converges to the same forces
    (1.9 iterations a step, at most 4, residual below 1e-11 N on that run).
    """
    if law.pressure_exponent == 1.0:
        return jnp.ones_like(fn)
    f0 = law.reference_force
    m = law.pressure_exponent
    return jnp.minimum(m * jnp.power(jnp.maximum(fn, 1e-12 * f0) / f0, m - 1.0), SLOPE_CAP)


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
    factor : (Jinv (2n, 2n), pattern (3n,) bool, slopes (2n,))
        Inverse of the Jacobian of ``pattern`` (``stick``, ``active``, slip direction) and of the
        friction-limit and surface slopes ``slopes``, carried between steps (start: :func:`initial_factor`).
    tol : float
        Stop when ``max |R| <= tol * max(sum Fn, tiny)`` (N).
    max_iter : int

    Returns
    -------
    ft, fn : (n,) forces (N); ``ux, uy`` (n,) final displacements (m);
    state : int (n,) SEPARATED / STICK / SLIP; ``resid`` max |R| (N); ``iters`` Newton iterations;
    ``n_lu`` full inversions among them (Woodbury updates not counted); ``factor`` for the next step.
    """
    n = X0.shape[0]
    rt, rn = row_scales(W)
    large = 2 * n >= PRODUCT_BOUND_UNKNOWNS
    tilt = law.frame == "surface"   # Coulomb's law on the surface's tangent and normal (module docstring)

    def local(ft, fn, zs):
        """``(T, N)`` (n,) each: the forces (N) on the surface's tangent and normal under slopes ``zs``; ``(Ft, Fn)``
        themselves with the small-slope law."""
        return surface_components(ft, fn, zs) if tilt else (ft, fn)

    sg = jnp.concatenate([jnp.ones(n), -jnp.ones(n)])

    def limit(fn):
        """The friction limit ``tau = mu L(Fn)`` (n,) (N) of each node under the normal forces ``fn`` (N)."""
        return mu * law.load_term(jnp.maximum(fn, 0.0))

    def limit_slope(fn):
        """``d tau / d Fn`` (n,) as it enters the Jacobian (capped, :func:`_load_slope`)."""
        return mu * _load_slope(law, fn)

    def response(v):
        """``W (sg v)``: the displacement change (2n,) (m) under the force change ``v`` = (dFt, dFn) (N)."""
        return W @ (sg * v)

    def displacement(z):
        """The nodes' displacements (2n,) (m) under the forces ``z`` = (Ft, Fn) (N)."""
        return u_free + response(z)

    def kinematics(u):
        """Gap (n,) and slip ``d`` (n,) (m) at the displacements ``u``, and the surface slope (n,) under each node."""
        x, y = X0 + u[:n], Y0 + u[n:]
        h, zs = jax.jvp(height, (x - shift,), (jnp.ones(n),))   # height and slope (elementwise profile)
        return level - h - y, x - x_prev - dshift, zs

    def parts(z, u, kin=None):
        """Residual, pattern, slip sign and slopes at the forces ``z`` and their displacements ``u``, and ``u``."""
        gap, d, zs = kinematics(u) if kin is None else kin
        ft, fn = local(z[:n], z[n:], zs)
        an = fn - rn * gap
        active = an > 0
        tau = jnp.where(active, limit(fn), 0.0)
        at = ft - rt * d
        stick = active & (tau > 0) & (jnp.abs(at) <= tau)   # no friction: no sticking row (it may be a zero row)
        R = jnp.concatenate([ft - jnp.clip(at, -tau, tau), fn - jnp.maximum(an, 0.0)])
        slope = jnp.where(active & ~stick, jnp.sign(at) * limit_slope(fn), 0.0)
        # the surface frame's separated rows are rotations by the slope under the node: it is carried for every node
        return R, active, stick, at > 0, jnp.concatenate([slope, zs if tilt else jnp.where(active, zs, 0.0)]), u

    def apply(v, w, stick, active, slope):
        """``J v`` of the pattern ``(stick, active)`` and slopes ``slope`` (2n,) without forming ``J``, from
        ``w = W (sg v)``: the product that also moves the displacements by the step ``v``."""
        if not tilt:
            return jnp.concatenate([jnp.where(stick, rt * w[:n], v[:n] - slope[:n] * v[n:]),
                                    jnp.where(active, -rn * (w[n:] + slope[n:] * w[:n]), v[n:])])
        pt, qt, pn, qn = sparse_coefficients(slope[:n], slope[n:], True)
        return jnp.concatenate([jnp.where(stick, rt * w[:n], pt * v[:n] + qt * v[n:]),
                                jnp.where(active, -rn * (w[n:] + slope[n:] * w[:n]), pn * v[:n] + qn * v[n:])])

    def rows(idx, pattern, slopes):
        return jacobian_rows(W, rt, rn, idx, pattern[:n], pattern[n:2 * n], slopes[:n], slopes[n:], tilt)

    def fold(Ji, todo, pat1, slope1):
        """The inverse with its rows ``todo`` replaced by those of the pattern and slopes ``(pat1, slope1)`` (the old rows
        are those of the carried inverse's own matrix, :func:`replace_rows`),
        :data:`MAX_RANK` rows a Woodbury block. On a large solve, rows that become
        identity-type (separated, slipping) go first, in blocks of their own, which need no product with the inverse."""
        ident = jnp.concatenate([~pat1[:n], ~pat1[n:2 * n]])   # the new row is e_t - slope e_n, or e_n
        cols = jnp.arange(2 * n)[None, :]

        def block(c):
            Ji, todo = c
            pick = jnp.where(jnp.any(todo & ident), todo & ident, todo) if large else todo
            idx = jnp.nonzero(pick, size=MAX_RANK, fill_value=0)[0]
            use = jnp.arange(MAX_RANK) < jnp.sum(pick)
            e = (cols == idx[:, None]).astype(Ji.dtype)
            product = lambda V: rows(idx, pat1, slope1).astype(Ji.dtype) @ Ji - e   # noqa: E731
            if large and tilt:   # the two-entry rows of the surface frame (jacobian.sparse_coefficients)
                i, tang = idx % n, idx < n
                pt, qt, pn, qn = sparse_coefficients(slope1[:n], slope1[n:], True)
                P = jnp.where(tang, pt[i], pn[i]).astype(Ji.dtype)[:, None]
                Q = jnp.where(tang, qt[i], qn[i]).astype(Ji.dtype)[:, None]
                V = P * Ji[i] + Q * Ji[n + i] - e
                V = dense.when(jnp.any(pick & ~ident), product, V)
            elif large:
                i, tang = idx % n, idx < n
                V = Ji[idx] - jnp.where(tang, slope1[i], 0.0).astype(Ji.dtype)[:, None] * Ji[n + i] - e
                V = dense.when(jnp.any(pick & ~ident), product, V)
            else:
                V = product(None)
            V = jnp.where(use[:, None], V, 0.0)
            return replace_rows(Ji, V, idx), todo & ~jnp.zeros(2 * n, bool).at[idx].max(use)

        return jax.lax.while_loop(lambda c: jnp.any(c[1]), block, (Ji, todo))[0]

    def release(z, c):
        """One pass of the release cascade (:data:`RELEASE_CASCADE`): the nodes whose Newton point ``z - dz`` breaks
        their own branch by its forces alone (a sticking node past its friction limit, a touching node pulled) are
        released on the linear model at ``z`` (slipping in the direction of their force, or separated), folded into
        the inverse, and the Newton step is taken again on that branch."""
        Ji, dz, stick, active, pos, slope, Rb, pat, slope0, k, _ = c
        ft, fn = local(z[:n], z[n:], slope[n:])
        zt = z - dz
        ftt, fnt = local(zt[:n], zt[n:], slope[n:])
        rel_n = active & (fnt < 0)
        rel_t = stick & ~rel_n & (jnp.abs(ftt) > limit(fnt))
        sgn = jnp.sign(ftt)
        stick1, active1 = stick & ~rel_t & ~rel_n, active & ~rel_n
        pos1 = jnp.where(rel_t, ftt > 0, pos) & active1 & ~stick1
        slope1 = jnp.concatenate([jnp.where(rel_t, sgn * limit_slope(fn), jnp.where(rel_n, 0.0, slope[:n])),
                                  slope[n:] if tilt else jnp.where(rel_n, 0.0, slope[n:])])
        tau = limit(fn)
        Rb1 = jnp.concatenate([jnp.where(rel_t, ft - sgn * tau, jnp.where(rel_n, ft, Rb[:n])), jnp.where(rel_n, fn, Rb[n:])])
        chg = jnp.concatenate([rel_t | rel_n, rel_n])
        pat1 = jnp.concatenate([stick1, active1, pos1])
        slope01 = jnp.where(chg, slope1, slope0)

        def refold(q):
            Ji = fold(q[0], chg, pat1, slope01)
            return Ji, newton_step(Ji, Rb1)

        any_ = jnp.any(chg)
        Ji, dz = dense.when(any_, refold, (Ji, dz))
        return Ji, dz, stick1, active1, pos1, slope1, Rb1, pat1, slope01, k + 1, any_

    def body(carry):
        z, it, n_lu, (R, active, stick, pos, slope, u), (Ji, pat, slope0) = carry
        r = jnp.max(jnp.abs(R))
        close = jnp.abs(slope - slope0) <= jnp.concatenate([SLOPE_RTOL * jnp.abs(slope0[:n]) + 1e-300,
                                                             jnp.full(n, SURFACE_SLOPE_ATOL)])
        tch = (stick != pat[:n]) | ~close[:n]
        if tilt:   # a non-sticking node's tangential row also turns with the surface slope
            tch = tch | (~stick & ~close[n:])
        ch = jnp.concatenate([tch, (active != pat[n:2 * n]) | ~close[n:]])   # changed rows
        new_pat = jnp.concatenate([stick, active, pos & active & ~stick])
        new_slope = jnp.where(ch, slope, slope0)

        Ji = fold(Ji, ch, new_pat, slope)
        dz = newton_step(Ji, R)
        Rl = R
        if RELEASE_CASCADE and large:
            c = (Ji, dz, stick, active, pos, slope, R, new_pat, new_slope, jnp.asarray(0), jnp.asarray(True))
            Ji, dz, stick, active, pos, slope, Rl, new_pat, new_slope, _, _ = jax.lax.while_loop(
                lambda c: c[-1] & (c[-2] < CASCADE_PASSES), lambda c: release(z, c), c)
        # the one product with W of the iteration: it checks an updated inverse's step and moves the displacements
        wdz = response(dz)

        def invert(c):
            # inverted in double and rounded: a single-precision Gauss-Jordan would lose cond(J) eps32
            Ji = dense.inverse(rows(jnp.arange(2 * n), new_pat, slope)).astype(c[0].dtype)
            dz = newton_step(Ji, Rl)
            return Ji, dz, response(dz), slope, jnp.asarray(1, jnp.int32)

        def check(c):
            # the updates are accepted if their Newton step solves the new system accurately, after at most
            # REFINE_STEPS steps of iterative refinement with the same inverse; else (an ill-conditioned
            # update) the Jacobian is inverted afresh
            def refine(q):
                k, dz, _, e = q
                dz = dz - newton_step(c[0], e)
                wdz = response(dz)
                return k + 1, dz, wdz, apply(dz, wdz, stick, active, slope) - Rl

            def inexact(q):
                return ~(jnp.max(jnp.abs(q[3])) <= UPDATE_CHECK * r)

            q = (jnp.asarray(0), c[1], c[2], apply(c[1], c[2], stick, active, slope) - Rl)
            q = jax.lax.while_loop(lambda q: (q[0] < REFINE_STEPS) & inexact(q), refine, q)
            return dense.when(inexact(q), invert, (c[0], q[1], q[2], c[3], c[4]))

        # an unchanged inverse was checked when it was made: no check then
        Ji, dz, wdz, new_slope, nf = dense.when(jnp.any(ch) | jnp.any(Rl != R), check,
                                                (Ji, dz, wdz, new_slope, jnp.asarray(0, jnp.int32)))
        z, p = line_search(z, u, dz, wdz, jnp.sum(R * R))
        return z, it + 1, n_lu + nf, p, (Ji, new_pat, new_slope)

    def line_search(z, u, dz, wdz, m0):
        """``z - a dz`` and its parts, with ``a = 1, 1/2, ...`` (at most :data:`LINE_SEARCH_HALVINGS` halvings): the
        first that lowers ``|R|^2`` by the Armijo fraction, else the last tried. The displacements are affine in
        the forces, ``u - a wdz`` with ``wdz = W (sg dz)``, so a trial costs no product with ``W``."""
        def cond(c):
            a, k, p = c
            m = jnp.sum(p[0] * p[0])
            return (k < LINE_SEARCH_HALVINGS) & ~(m <= (1.0 - ARMIJO * a) * m0)

        def halve(c):
            a, k, _ = c
            return a / 2, k + 1, parts(z - (a / 2) * dz, u - (a / 2) * wdz)

        a, _, p = jax.lax.while_loop(cond, halve, (jnp.asarray(1.0), jnp.asarray(0), parts(z - dz, u - wdz)))
        return z - a * dz, p

    def predict(z0, u0, factor):
        """One Newton step on the carried pattern's own branch of ``R`` (the previous step's contact states and
        slip directions kept), with the carried inverse: no row changes, so no Woodbury block. Taken when it
        lowers ``|R|^2`` (else the iteration starts from ``z0``); counted as an iteration."""
        Ji, pat, _ = factor
        stick_c, active_c, pos_c = pat[:n], pat[n:2 * n], pat[2 * n:]
        kin = kinematics(u0)
        gap, d, zs = kin
        ft, fn = local(z0[:n], z0[n:], zs)
        tau = limit(fn)
        Rt = jnp.where(stick_c, rt * d, jnp.where(active_c, ft - jnp.where(pos_c, tau, -tau), ft))
        Rb = jnp.concatenate([Rt, jnp.where(active_c, rn * gap, fn)])
        p0 = parts(z0, u0, kin)
        m0 = jnp.sum(p0[0] * p0[0])
        done = ~above_tol(p0[0], z0[n:])
        dz = newton_step(Ji, Rb)
        z1 = z0 - dz
        p1 = parts(z1, u0 - response(dz))
        take = ~done & (jnp.sum(p1[0] * p1[0]) < m0)
        pick = lambda a, b: jax.tree_util.tree_map(lambda u, v: jnp.where(take, u, v), a, b)  # noqa: E731
        return pick(z1, z0), pick(p1, p0), jnp.where(take, 1, 0).astype(jnp.asarray(0).dtype)

    def above_tol(R, fn):
        """The stopping test's negation: ``max |R| > tol * sum |Fn|``."""
        return jnp.max(jnp.abs(R)) > tol * jnp.maximum(jnp.sum(jnp.abs(fn)), 1e-30)

    def unconverged(carry):
        z, _, _, p, _ = carry
        return above_tol(p[0], z[n:])

    def cond(carry):
        return (carry[1] < max_iter) & unconverged(carry)

    z0 = jnp.concatenate([ft0, fn0])
    u0 = displacement(z0)
    zero = jnp.asarray(0, jnp.int32)
    if PREDICTOR:
        z1, p1, it1 = predict(z0, u0, factor)
        out = jax.lax.while_loop(cond, body, (z1, it1, zero, p1, factor))

        def retry(out):
            # the iteration cycled from the predicted start (seen once in 2400 steps of a sub-linear law at a
            # patch's edge): start again from the previous step's forces, keeping the carried inverse
            _, it, nl, _, fac = out
            z, it2, nl2, p, fac = jax.lax.while_loop(cond, body, (z0, jnp.asarray(0, it.dtype), nl, parts(z0, u0), fac))
            return z, it + it2, nl2, p, fac

        out = dense.when((it1 > 0) & unconverged(out), retry, out)
    else:
        out = jax.lax.while_loop(cond, body, (z0, jnp.asarray(0), zero, parts(z0, u0), factor))
    z, iters, n_lu, (R, active, stick, *_), factor = out
    resid = jnp.max(jnp.abs(R))
    state = jnp.where(active, jnp.where(stick, STICK, SLIP), SEPARATED).astype(jnp.int32)
    fn = jnp.where(active, z[n:], 0.0)
    ft = jnp.where(active, z[:n], 0.0)
    u = displacement(jnp.concatenate([ft, fn]))   # afresh: the forces masked to the touching nodes
    return ft, fn, u[:n], u[n:], state, resid, iters, n_lu, factor
