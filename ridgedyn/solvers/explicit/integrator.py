"""Explicit central-difference (velocity Verlet) time stepping with exact kinematic contact, in JAX.

Semi-discrete system ``M u'' + C u' + K u = f_contact + f_core`` with the
HRZ-lumped ``M``, Rayleigh ``C = alpha M + beta K`` (damping force from the
lagged half-step velocity), the contact corrector of :mod:`ridgedyn.physics.contact`
and, in force mode, a rigid core carrying the skin's base (one vertical DOF,
mass ``core_mass`` plus the base nodes' own lumped mass, pushed by the
prescribed normal force).

One matrix-vector product per step: the state carries ``Ku = K u_n`` and
``Kv = K v_{n-1/2}``; the step computes ``K v_{n+1/2}`` element by element
(gather to ``(nel, 12)``, batched 12x12 products, scatter-add) and updates
``Ku`` by ``dt K v_{n+1/2}`` (``u_{n+1} - u_n = dt v_{n+1/2}`` exactly), so the
damping force, the base reaction and the energies cost no second product.

Energies. With ``v = v_{n+1/2}`` and ``u_bar = (u_n + u_{n+1}) / 2`` the quantity

    E* = 1/2 v.M v - dt^2/8 v.K v + 1/2 u_bar.K u_bar

changes over a step by exactly the work of the non-elastic forces over the
centred displacement ``(u_{n+1} - u_{n-1}) / 2`` (the discrete energy
identity of central difference). The outputs ``kinetic`` (first two terms)
and ``strain`` (last term) use it; damping work uses the same centred
displacement; the friction dissipation ``-Ft (dx - ds)`` and the external
work of the moving surface ``Ft ds - Fn dy`` (plus the core force's work) are
accumulated with the step's own increments, so the energy balance error
``E* + D_damp + D_fric - W_ext`` is a genuine, non-zero check.

Two drivers run the same step: a chunked :func:`jax.lax.scan` (samples) over
:func:`jax.lax.fori_loop` (steps per sample), and :func:`diffrax.diffeqsolve`
with the custom :class:`CentralDifference` solver, ``SaveAt(ts=...)`` and a
progress meter.
"""
from __future__ import annotations

import warnings

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp

from ridgedyn.physics.contact import FrictionLaw, correct
from ridgedyn.physics.scan import LoadProtocol, ScanProtocol
from ridgedyn.physics.surfaces import Surface


class ElementOperator(eqx.Module):
    """``K x`` element by element: ``K = sum_e P_e^T K_e P_e``.

    Elements whose stiffness matrices coincide (same shape and orientation: most
    of a structured mesh) share one matrix, so a product is one gather of ``x``
    to ``(nel, nd)``, one small dense GEMM per distinct matrix and one
    scatter-add, without streaming ``nel`` matrices from memory.

    Attributes
    ----------
    Ke : array (n_types, nd, nd)
        Distinct element stiffness matrices (N/m).
    dofs : int array (nel, nd)
        Global DOFs of the elements, grouped by type.
    bounds : tuple of int
        ``dofs[bounds[g]:bounds[g+1]]`` are the elements of type ``g``.
    """

    Ke: jnp.ndarray
    dofs: jnp.ndarray
    bounds: tuple = eqx.field(static=True)

    @classmethod
    def from_elements(cls, Ke, dofs, rtol: float = 1e-10, max_types_fraction: float = 0.25) -> "ElementOperator":
        """Group identical element matrices (to ``rtol`` of the largest entry)."""
        import numpy as np

        Ke = np.asarray(Ke, float)
        dofs = np.asarray(dofs, np.int64)
        key = np.round(Ke.reshape(len(Ke), -1) / (np.abs(Ke).max() * rtol)).astype(np.int64)
        _, first, types = np.unique(key, axis=0, return_index=True, return_inverse=True)
        types = types.ravel()
        if len(first) > max_types_fraction * len(Ke):  # unstructured: one matrix per element
            return cls(jnp.asarray(Ke), jnp.asarray(dofs), tuple(range(len(Ke) + 1)))
        order = np.argsort(types, kind="stable")
        counts = np.bincount(types, minlength=len(first))
        bounds = tuple(int(b) for b in np.concatenate([[0], np.cumsum(counts)]))
        return cls(jnp.asarray(Ke[first]), jnp.asarray(dofs[order]), bounds)

    def __call__(self, x):
        xe = x.at[self.dofs].get(mode="promise_in_bounds")
        if len(self.bounds) - 1 == self.Ke.shape[0] and self.Ke.shape[0] == self.dofs.shape[0]:
            fe = jnp.einsum("eij,ej->ei", self.Ke, xe)
        else:
            fe = jnp.concatenate([xe[a:b] @ self.Ke[g].T for g, (a, b) in
                                  enumerate(zip(self.bounds[:-1], self.bounds[1:]))], axis=0)
        return jnp.zeros_like(x).at[self.dofs].add(fe, mode="promise_in_bounds")


class State(eqx.Module):
    """Integrator state after step ``n`` (``t_n = n dt``).

    Attributes
    ----------
    n : int
        Step index.
    u : (ndof,) displacement ``u_n`` (m); v : (ndof,) velocity ``v_{n-1/2}`` (m/s).
    Ku, Kv : (ndof,)
        ``K u_n`` and ``K v_{n-1/2}``.
    fn, ft : (nc,)
        Contact forces of the last step (N); ``cstate`` (nc,) int; ``slip`` (nc,) slip rates (m/s).
    w_damp, w_fric, w_ext, w_contact : float
        Accumulated damping and friction dissipation, external work done by the surface (and the core
        load), and the centred work of the contact and core forces on the body (J).
    bad_step : int
        First step at which a blow-up was detected (-1: none).
    """

    n: jnp.ndarray
    u: jnp.ndarray
    v: jnp.ndarray
    Ku: jnp.ndarray
    Kv: jnp.ndarray
    fn: jnp.ndarray
    ft: jnp.ndarray
    cstate: jnp.ndarray
    slip: jnp.ndarray
    w_damp: jnp.ndarray
    w_fric: jnp.ndarray
    w_ext: jnp.ndarray
    w_contact: jnp.ndarray
    e0: jnp.ndarray
    bad_step: jnp.ndarray


class ExplicitSystem(eqx.Module):
    """Everything the time step needs (arrays as JAX leaves, switches static).

    Attributes
    ----------
    K : ElementOperator
    m : (ndof,) lumped masses (kg), contact mass scaling included.
    minv : (ndof,) inverse masses, 0 on constrained DOFs (and on the core DOFs in force mode).
    core : (ndof,) 1 on the base y-DOFs in force mode (the core DOF), else 0.
    core_mass : float
        Total rigid-core mass (kg) incl. the base nodes' masses (force mode).
    core_extra : float
        The prescribed core mass alone (kg), for the kinetic energy.
    alpha, beta : float
        Rayleigh coefficients (1/s, s).
    dt : float
        Time step (s).
    cx, cy : int (nc,)
        x and y DOFs of the contact nodes; ``X0, Y0`` their reference positions (m).
    apex_y : float
        Reference level of the surface (m): the apex height.
    """

    K: ElementOperator
    m: jnp.ndarray
    minv: jnp.ndarray
    core: jnp.ndarray
    core_mass: jnp.ndarray = eqx.field(converter=jnp.asarray)
    core_extra: jnp.ndarray = eqx.field(converter=jnp.asarray)
    alpha: jnp.ndarray = eqx.field(converter=jnp.asarray)
    beta: jnp.ndarray = eqx.field(converter=jnp.asarray)
    dt: jnp.ndarray = eqx.field(converter=jnp.asarray)
    cx: jnp.ndarray
    cy: jnp.ndarray
    X0: jnp.ndarray
    Y0: jnp.ndarray
    apex_y: jnp.ndarray = eqx.field(converter=jnp.asarray)
    surface: Surface
    scan: ScanProtocol
    load: LoadProtocol
    law: FrictionLaw
    blowup_factor: jnp.ndarray = eqx.field(converter=jnp.asarray)
    force_mode: bool = eqx.field(static=True)

    # ------------------------------------------------------------------ one step
    def level(self, t):
        """Height (m) of the surface reference line at ``t``: the apex level minus the indentation."""
        if self.force_mode:
            return jnp.asarray(self.apex_y)
        return self.apex_y - self.load.value(t)

    def core_force(self, t):
        return self.load.value(t) if self.force_mode else jnp.asarray(0.0)

    def initial_state(self, u0=None, v0=None) -> State:
        nd = self.m.shape[0]
        nc = self.cx.shape[0]
        u = jnp.zeros(nd) if u0 is None else jnp.asarray(u0, dtype=jnp.float64)
        v = jnp.zeros(nd) if v0 is None else jnp.asarray(v0, dtype=jnp.float64)
        Ku, Kv = self.K(u), self.K(v)
        z = jnp.zeros(nc)
        s = State(jnp.asarray(0, jnp.int64), u, v, Ku, Kv, z, z, jnp.zeros(nc, jnp.int32), z,
                  *(jnp.zeros(()) for _ in range(4)), jnp.zeros(()), jnp.asarray(-1, jnp.int64))
        # strongly typed scalars (as the step returns them): the chunk runner compiles once, not twice
        return eqx.tree_at(lambda q: q.e0, s, self.energy(s)[2])

    def step(self, st: State) -> State:
        """Advance one step: predictor, contact corrector, one K-product, energy bookkeeping."""
        dt = self.dt
        tn = st.n * dt
        t1 = (st.n + 1) * dt
        damp = self.alpha * self.m * st.v + self.beta * st.Kv
        f = -st.Ku - damp
        fcore = self.core_force(tn)
        if self.force_mode:
            a_core = (jnp.sum(f * self.core) + fcore) / self.core_mass
            acc = f * self.minv + self.core * a_core
        else:
            acc = f * self.minv
        v_pred = st.v + dt * acc
        u_pred = st.u + dt * v_pred
        s0, s1 = self.scan.position(tn), self.scan.position(t1)
        x_prev = self.X0 + st.u[self.cx]
        y_prev = self.Y0 + st.u[self.cy]
        x_new, y_new, fn, ft, cstate, slip = correct(
            self.X0 + u_pred[self.cx], self.Y0 + u_pred[self.cy], x_prev, self.m[self.cx], self.m[self.cy], dt,
            self.level(t1), s1, s1 - s0, self.surface.height, self.law, st.cstate, st.slip)
        u1 = u_pred.at[self.cx].set(x_new - self.X0).at[self.cy].set(y_new - self.Y0)
        v1 = v_pred.at[self.cx].set((x_new - x_prev) / dt).at[self.cy].set((y_new - y_prev) / dt)
        Kv1 = self.K(v1)
        Ku1 = st.Ku + dt * Kv1
        vbar = 0.5 * (st.v + v1)
        w_damp = st.w_damp + dt * jnp.dot(vbar, damp)
        w_contact = st.w_contact + dt * (jnp.dot(vbar[self.cx], ft) - jnp.dot(vbar[self.cy], fn))
        w_fric = st.w_fric - jnp.dot(ft, x_new - x_prev - (s1 - s0))
        w_ext = st.w_ext + jnp.dot(ft, jnp.full_like(ft, s1 - s0)) - jnp.dot(fn, y_new - y_prev)
        if self.force_mode:
            vc = jnp.sum(vbar * self.core) / jnp.maximum(jnp.sum(self.core), 1.0)
            w_ext = w_ext + dt * vc * fcore
            w_contact = w_contact + dt * vc * fcore  # w_contact: work of every external force on the body
        new = State(st.n + 1, u1, v1, Ku1, Kv1, fn, ft, cstate, slip, w_damp, w_fric, w_ext, w_contact,
                    st.e0, st.bad_step)
        ke = 0.5 * jnp.dot(self.m, v1 * v1)
        bound = self.blowup_factor * (st.e0 + jnp.abs(w_ext)) + 1e-300
        bad = ~jnp.isfinite(ke) | (ke > bound)
        return eqx.tree_at(lambda q: q.bad_step, new,
                           jnp.where((st.bad_step < 0) & bad, st.n + 1, st.bad_step))

    # ------------------------------------------------------------ diagnostics
    def energy(self, st: State):
        """``(kinetic, strain, total)`` (J) of the discrete invariant at ``t_{n-1/2}``."""
        dt = self.dt
        v = st.v
        kin = 0.5 * jnp.dot(self.m, v * v) - dt * dt / 8 * jnp.dot(v, st.Kv)
        if self.force_mode:
            vc = jnp.sum(v * self.core) / jnp.maximum(jnp.sum(self.core), 1.0)
            kin = kin + 0.5 * self.core_extra * vc * vc
        ub = st.u - 0.5 * dt * v
        Kub = st.Ku - 0.5 * dt * st.Kv
        strain = 0.5 * jnp.dot(ub, Kub)
        return kin, strain, kin + strain

    def reaction(self, st: State):
        """Internal force vector ``K u_n + C v_{n-1/2}`` (N): the reaction on constrained DOFs."""
        return st.Ku + self.alpha * self.m * st.v + self.beta * st.Kv


# ---------------------------------------------------------------- scan driver
def _chunk(system: ExplicitSystem, sampler, st: State, n_sub: int, n_samples: int):

    def advance(s):
        return jax.lax.fori_loop(0, n_sub, lambda i, q: system.step(q), s)

    def one(s, _):
        out = sampler(system, s)
        s = jax.lax.cond(s.bad_step < 0, advance, lambda q: q, s)
        return s, out

    return jax.lax.scan(one, st, None, length=n_samples)


@eqx.filter_jit
def run_chunk(system: ExplicitSystem, sampler, st: State, n_sub: int, n_samples: int):
    """``(state, outputs)`` after ``n_samples`` samples of ``n_sub`` steps (jitted; cached per shapes).

    Each sample records ``sampler(system, state)`` at the start of its interval,
    then advances ``n_sub`` steps; once a blow-up is flagged the remaining
    samples are skipped (state frozen).
    """
    return _chunk(system, sampler, st, n_sub, n_samples)


@eqx.filter_jit
def run_chunk_batch(K: ElementOperator, systems: ExplicitSystem, sampler, states: State, n_sub: int, n_samples: int):
    """:func:`run_chunk` vmapped over a batch of systems that share the stiffness operator ``K``.

    ``systems`` holds the batched leaves (leading axis = batch) with ``K`` set to ``None``.
    """

    def one(sysb, st):
        sysm = eqx.tree_at(lambda s: s.K, sysb, K, is_leaf=lambda x: x is None)
        return _chunk(sysm, sampler, st, n_sub, n_samples)

    return jax.vmap(one)(systems, states)


def make_chunk_runner(system: ExplicitSystem, sampler, n_sub: int, n_samples: int):
    """``run(state) -> (state, outputs)``: :func:`run_chunk` with everything else bound."""
    return lambda st: run_chunk(system, sampler, st, n_sub, n_samples)


# ------------------------------------------------------------- diffrax driver
class _NearestInterpolation(diffrax.AbstractLocalInterpolation):
    """Zero-order hold onto the nearest step end (samples fall on steps; states are not blended)."""

    t0: jnp.ndarray
    t1: jnp.ndarray
    y0: State
    y1: State

    def evaluate(self, t0, t1=None, left=True):
        if t1 is not None:
            raise NotImplementedError("increments of the contact state are not defined")
        right = (t0 - self.t0) > 0.5 * (self.t1 - self.t0)
        return jax.tree_util.tree_map(lambda a, b: jnp.where(right, b, a), self.y0, self.y1)


class CentralDifference(diffrax.AbstractSolver):
    """diffrax solver: one explicit contact step of ``args`` (an :class:`ExplicitSystem`) per step.

    Use with ``ConstantStepSize`` and ``dt0 = system.dt``; the term is ignored.
    """

    term_structure = diffrax.AbstractTerm
    interpolation_cls = _NearestInterpolation

    def order(self, terms):
        return 2

    def init(self, terms, t0, t1, y0, args):
        return None

    def step(self, terms, t0, t1, y0, args, solver_state, made_jump):
        y1 = args.step(y0)
        return y1, None, dict(y0=y0, y1=y1), None, diffrax.RESULTS.successful

    def func(self, terms, t0, y0, args):  # pragma: no cover - not an ODE right-hand side
        raise NotImplementedError


@eqx.filter_jit
def run_chunk_diffrax(system: ExplicitSystem, sampler, st: State, n_sub: int, n_samples: int, progress: bool):
    """As :func:`run_chunk`, through :func:`diffrax.diffeqsolve` with :class:`CentralDifference`."""
    T = system.dt * n_sub
    t0 = st.n * system.dt
    ts = t0 + T * jnp.arange(n_samples)
    meter = diffrax.TqdmProgressMeter() if progress else diffrax.NoProgressMeter()
    with warnings.catch_warnings():
        # diffrax pre-fills its output buffers with inf, which NumPy warns about for the integer contact states
        warnings.filterwarnings("ignore", "invalid value encountered in cast", RuntimeWarning)
        sol = _solve(system, sampler, st, t0, ts, T, n_sub, n_samples, meter)
    outs, final = sol.ys
    return jax.tree_util.tree_map(lambda a: a[0], final), outs


def _solve(system, sampler, st, t0, ts, T, n_sub, n_samples, meter):
    return diffrax.diffeqsolve(
        diffrax.ODETerm(lambda t, y, a: y), CentralDifference(), t0=t0, t1=t0 + T * n_samples, dt0=system.dt,
        y0=st, args=system,
        saveat=diffrax.SaveAt(subs=[diffrax.SubSaveAt(ts=ts, fn=lambda t, y, a: sampler(a, y)),
                                    diffrax.SubSaveAt(t1=True)]),
        stepsize_controller=diffrax.ConstantStepSize(), max_steps=n_sub * n_samples + 8,
        progress_meter=meter, throw=False)


def make_diffrax_runner(system: ExplicitSystem, sampler, n_sub: int, n_samples: int, progress: bool):
    """``run(state) -> (state, outputs)`` with :func:`diffrax.diffeqsolve` over ``n_samples`` samples."""
    return lambda st: run_chunk_diffrax(system, sampler, st, n_sub, n_samples, progress)
