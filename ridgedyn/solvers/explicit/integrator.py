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
accumulated with the step's own increments.

The energy balance ``E + D_damp + D_visc + D_fric + D_impact - W_ext - E0`` is
computed from independently accumulated terms, none of them defined as its residual:
the contact-constraint loss ``impact_dissipated`` is accumulated from the corrector's
impulses and velocities alone, ``sum 1/2 m (v_{n+1/2} - v_pred) . (v_{n+1/2} - v_{n-1/2})``
over the contact DOFs (the loss ``1/2 m w^2`` of a node arriving at relative speed ``w``
and stopped within one step: an inelastic impact; Abaqus/Explicit's ALLCCDW); the
friction and external work from the surface's and the nodes' increments; the
viscous dissipation from its closed-form integral over each step (O(dt) apart from
the centred work the body does on the arms). The balance therefore fails when the
corrector's forces, the friction or external work bookkeeping, the energies or the
viscoelastic model disagree. For an elastic skin the contact-constraint loss equals
the work the discrete identity needs to round-off (it is that work written in the
corrector's impulses), so there the balance checks the bookkeeping against the
impulses; with the Maxwell arms it also checks the arms' dissipation. The identity
itself (``E* + D_damp + W_arms = W_body + E0``, ``W_body`` the centred work of the
contact and core forces) is reported separately (``energy_identity_error``).

A viscoelastic skin (:mod:`ridgedyn.physics.viscoelastic`) splits the internal
force into ``g_inf K u`` (which takes the place of ``K`` in ``E*``) and the Maxwell
arms' ``sum_i K h_i``; ``K h_i`` is carried in the state and updated with the
``K v_{n+1/2}`` the step computes, so a step still costs one K-product. The arms'
stored energy is part of ``strain``, their dissipation (integrated exactly over each
step) is ``viscous_dissipated``. A fluid core (:mod:`ridgedyn.physics.fluid_core`)
adds a rank-one stiffness integrated with the trapezoidal average (no effect on the
stable step); its energy ``p^2 V / (2 K_f)`` is part of ``strain``.

Two drivers run the same step (:mod:`ridgedyn.solvers.explicit.drivers`): a chunked
:func:`jax.lax.scan` over samples, and :func:`diffrax.diffeqsolve` with a custom solver.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ridgedyn.physics.contact import FrictionLaw, correct, sliding_normal_work, stick_tally
from ridgedyn.physics.fluid_core import FluidLayer
from ridgedyn.physics.scan import LoadProtocol, ScanProtocol
from ridgedyn.physics.surfaces import Surface
from ridgedyn.physics.viscoelastic import ViscoelasticOperator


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
    w_impact : float
        Kinetic energy removed by the contact corrector, ``sum 1/2 m (v_{n+1/2} - v_pred)^2`` over the
        contact DOFs and steps (J), computed from the corrector's velocity jumps alone.
    h, H : (n_terms, ndof)
        Prony internal variables ``h_i`` at ``t_n`` and ``K h_i`` (empty for an elastic skin).
    w_visc, w_arm : float
        Viscous dissipation up to ``t_n`` (exact per step) and centred work of the body on the Maxwell
        arms (J).
    psi_half, visc_half : float
        The arms' stored energy and the viscous dissipation at ``t_{n-1/2}`` (means of the step ends),
        the time of the discrete energy ``E*`` (J).
    s, s_prev : float
        Fluid volume change at ``t_n`` and ``t_{n-1}`` (m^3; fluid core).
    uc, vc : float
        Core displacement ``u_c`` at ``t_n`` and velocity at ``t_{n-1/2}`` (fluid core in force control).
    n_stick, n_onset : int
        Node-steps in stick and stick onsets up to step ``n`` (:func:`ridgedyn.physics.contact.stick_tally`).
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
    w_impact: jnp.ndarray
    h: jnp.ndarray
    H: jnp.ndarray
    w_visc: jnp.ndarray
    w_arm: jnp.ndarray
    psi_half: jnp.ndarray
    visc_half: jnp.ndarray
    s: jnp.ndarray
    s_prev: jnp.ndarray
    uc: jnp.ndarray
    vc: jnp.ndarray
    n_stick: jnp.ndarray
    n_onset: jnp.ndarray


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
    visco : ViscoelasticOperator or None
        Prony terms of a viscoelastic skin (None: elastic, ``K`` the only stiffness).
    fluid : FluidLayer or None
        Fluid layer under the skin (None: rigid base or rigid core on the base DOFs).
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
    visco: ViscoelasticOperator | None = None
    fluid: FluidLayer | None = None

    # ------------------------------------------------------------------ one step
    def level(self, t):
        """Height (m) of the surface reference line at ``t``: the apex level minus the indentation."""
        if self.force_mode:
            return jnp.asarray(self.apex_y)
        return self.apex_y - self.load.value(t)

    def core_force(self, t):
        return self.load.value(t) if self.force_mode else jnp.asarray(0.0)

    def initial_state(self, u0=None, v0=None) -> State:
        """State at ``t = 0`` from ``u0``, ``v0`` (default 0).

        A viscoelastic skin starts with ``h_i = g_i u0`` (``u0`` applied suddenly from rest: the
        instantaneous response); the fluid volume change starts at ``b . u0`` (core at rest at 0).
        """
        nd = self.m.shape[0]
        nc = self.cx.shape[0]
        u = jnp.zeros(nd) if u0 is None else jnp.asarray(u0, dtype=jnp.float64)
        v = jnp.zeros(nd) if v0 is None else jnp.asarray(v0, dtype=jnp.float64)
        Ku, Kv = self.K(u), self.K(v)
        z = jnp.zeros(nc)
        zero = jnp.asarray(0.0)
        psi0 = zero
        if self.visco is not None:
            h = self.visco.g[:, None] * u[None, :]
            H = self.visco.g[:, None] * Ku[None, :]
            psi0 = 0.5 * jnp.sum(self.visco.g) * jnp.dot(u, Ku)
        else:
            h = H = jnp.zeros((0, nd))
        s0 = jnp.dot(self.fluid.w, u[self.fluid.dofs]) if self.fluid is not None else zero
        s_prev = s0 - self.dt * jnp.dot(self.fluid.w, v[self.fluid.dofs]) if self.fluid is not None else zero
        s = State(jnp.asarray(0, jnp.int64), u, v, Ku, Kv, z, z, jnp.zeros(nc, jnp.int32), z,
                  *(jnp.asarray(0.0) for _ in range(4)), jnp.asarray(0.0), jnp.asarray(-1, jnp.int64),
                  zero, h, H, zero, zero, psi0, zero, s0, s_prev, zero, zero, jnp.asarray(0, jnp.int64),
                  jnp.asarray(0, jnp.int64))
        return eqx.tree_at(lambda q: q.e0, s, self.energy(s)[2])

    def internal_force(self, st: State):
        """Elastic plus viscoelastic force ``K (g_inf u + sum h_i)`` (N), (ndof,)."""
        if self.visco is None:
            return st.Ku
        return self.visco.g_inf * st.Ku + jnp.sum(st.H, axis=0)

    def step(self, st: State) -> State:
        """Advance one step: predictor, contact corrector, one K-product, energy bookkeeping."""
        dt = self.dt
        tn = st.n * dt
        t1 = (st.n + 1) * dt
        damp = self.alpha * self.m * st.v + self.beta * st.Kv
        f = -self.internal_force(st) - damp
        fcore = self.core_force(tn)
        uc1 = vc1 = s1 = jnp.asarray(0.0)
        if self.fluid is not None:
            acc, ac, s1 = self._fluid_predictor(st, f, fcore)
            vc1 = st.vc + dt * ac
            uc1 = st.uc + dt * vc1
        elif self.force_mode:
            a_core = (jnp.sum(f * self.core) + fcore) / self.core_mass
            acc = f * self.minv + self.core * a_core
        else:
            acc = f * self.minv
        v_pred = st.v + dt * acc
        u_pred = st.u + dt * v_pred
        s0, s1_ = self.scan.position(tn), self.scan.position(t1)
        x_prev = self.X0 + st.u[self.cx]
        y_prev = self.Y0 + st.u[self.cy]
        x_new, y_new, fn, ft, cstate, slip = correct(
            self.X0 + u_pred[self.cx], self.Y0 + u_pred[self.cy], x_prev, self.m[self.cx], self.m[self.cy], dt,
            self.level(t1), s1_, s1_ - s0, self.surface.height, self.law, st.cstate, st.slip,
            grip=(self.minv[self.cx] > 0).astype(u_pred.dtype))   # a held x-DOF (side wall) is not moved
        u1 = u_pred.at[self.cx].set(x_new - self.X0).at[self.cy].set(y_new - self.Y0)
        v1 = v_pred.at[self.cx].set((x_new - x_prev) / dt).at[self.cy].set((y_new - y_prev) / dt)
        Kv1 = self.K(v1)
        Ku1 = st.Ku + dt * Kv1
        vbar = 0.5 * (st.v + v1)
        w_damp = st.w_damp + dt * jnp.dot(vbar, damp)
        w_contact = st.w_contact + dt * (jnp.dot(vbar[self.cx], ft) - jnp.dot(vbar[self.cy], fn))
        w_fric = st.w_fric - jnp.dot(ft, x_new - x_prev - (s1_ - s0))
        w_ext = st.w_ext + jnp.dot(ft, jnp.full_like(ft, s1_ - s0)) - jnp.dot(fn, y_new - y_prev)
        if self.law.frame == "surface":   # the normal force's work along the tilted slip is sliding's
            shared = sliding_normal_work(st.cstate, cstate, fn, y_new - y_prev, self.level(t1) - self.level(tn))
            w_fric, w_ext = w_fric + shared, w_ext + shared
        # contact-constraint loss from the corrector's impulses m (v1 - v_pred) and the velocity change
        # (v1 - v_{n-1/2}): 1/2 m w^2 for a node stopped within one step (independent of the work sums above)
        ix = jnp.dot(self.m[self.cx] * (v1[self.cx] - v_pred[self.cx]), v1[self.cx] - st.v[self.cx])
        iy = jnp.dot(self.m[self.cy] * (v1[self.cy] - v_pred[self.cy]), v1[self.cy] - st.v[self.cy])
        w_impact = st.w_impact + 0.5 * (ix + iy)
        if self.force_mode:
            if self.fluid is not None:
                vc = 0.5 * (st.vc + vc1)
            else:
                vc = jnp.sum(vbar * self.core) / jnp.maximum(jnp.sum(self.core), 1.0)
            w_ext = w_ext + dt * vc * fcore
            w_contact = w_contact + dt * vc * fcore  # w_contact: work of every external force on the body
        h1, H1, w_visc, w_arm = st.h, st.H, st.w_visc, st.w_arm
        psi_half, visc_half = st.psi_half, st.visc_half
        if self.visco is not None:
            a, b, c_hh, c_hd, c_dd = self.visco.coefficients(dt)
            hH = jnp.einsum("ij,ij->i", st.h, st.H)
            hKd = dt * (st.h @ Kv1)
            dKd = dt * dt * jnp.dot(v1, Kv1)
            dD = jnp.sum(c_hh * hH + c_hd * hKd + c_dd * dKd)
            w_visc = st.w_visc + dD
            w_arm = st.w_arm + dt * jnp.sum(st.H @ vbar)
            # h_{n+1}.K h_{n+1} from the recursion (K symmetric), then the step's midpoint values
            hH1 = a * a * hH + 2 * a * b * hKd + b * b * dKd
            psi_half = 0.25 * jnp.sum((hH + hH1) / self.visco.g)
            visc_half = st.w_visc + 0.5 * dD
            h1 = a[:, None] * st.h + b[:, None] * (dt * v1)[None, :]
            H1 = a[:, None] * st.H + b[:, None] * (dt * Kv1)[None, :]
        s_new, s_old = st.s, st.s_prev
        if self.fluid is not None:
            fl = self.fluid
            s_new = st.s + dt * (jnp.dot(fl.b, v1) - (fl.area * vc1 if self.force_mode else 0.0))
            s_old = st.s
        new = State(st.n + 1, u1, v1, Ku1, Kv1, fn, ft, cstate, slip, w_damp, w_fric, w_ext, w_contact,
                    st.e0, st.bad_step, w_impact, h1, H1, w_visc, w_arm, psi_half, visc_half, s_new, s_old,
                    uc1, vc1, *(a + b for a, b in zip((st.n_stick, st.n_onset), stick_tally(st.cstate, cstate))))
        ke = 0.5 * jnp.dot(self.m, v1 * v1)
        bound = self.blowup_factor * (st.e0 + jnp.abs(w_ext)) + 1e-300
        bad = ~jnp.isfinite(ke) | (ke > bound)
        return eqx.tree_at(lambda q: q.bad_step, new,
                           jnp.where((st.bad_step < 0) & bad, st.n + 1, st.bad_step))

    def _fluid_predictor(self, st: State, f, fcore):
        """Accelerations with the fluid's trapezoidal pressure ``-kappa (s_{n+1} + 2 s_n + s_{n-1}) / 4``.

        The free predictor gives the volume change ``s*`` the step would reach without the fluid force;
        the force adds ``-c kappa s_bar`` with ``c = dt^2 B.M^-1 B``, a scalar equation for ``s_{n+1}``.

        Returns
        -------
        acc : (ndof,) accelerations of the skin; ac : core acceleration (0 in displacement control);
        s1 : predicted ``s_{n+1}`` (m^3).
        """
        dt, fl = self.dt, self.fluid
        acc = f * self.minv
        ac0 = fcore / fl.core_mass if self.force_mode else jnp.asarray(0.0)
        bv = jnp.dot(fl.b, st.v + dt * acc)
        if self.force_mode:
            bv = bv - fl.area * (st.vc + dt * ac0)
        s_star = st.s + dt * bv
        ck = dt * dt * fl.bmb * fl.kappa
        s1 = (s_star - 0.25 * ck * (2 * st.s + st.s_prev)) / (1 + 0.25 * ck)
        pbar = -fl.kappa * 0.25 * (s1 + 2 * st.s + st.s_prev)
        acc = acc + pbar * fl.mb
        ac = ac0 - pbar * fl.area / fl.core_mass if self.force_mode else ac0
        return acc, ac, s1

    # ------------------------------------------------------------ diagnostics
    def energy(self, st: State):
        """``(kinetic, strain, total)`` (J) of the discrete invariant at ``t_{n-1/2}``.

        ``strain`` is the stored energy at ``t_{n-1/2}``: elastic (of ``g_inf K`` for a viscoelastic
        skin), plus the Maxwell arms' ``sum h_i.K h_i / (2 g_i)`` (mean of the step ends), plus the
        fluid's ``kappa ((s_{n-1} + s_n) / 2)^2 / 2``. See :meth:`energy_parts`.
        """
        kin, el, arms, fluid = self.energy_parts(st)
        strain = el + arms + fluid
        return kin, strain, kin + strain

    def energy_parts(self, st: State):
        """``(kinetic, elastic, arms, fluid)`` (J): the terms of :meth:`energy`."""
        dt = self.dt
        v = st.v
        g_inf = self.visco.g_inf if self.visco is not None else 1.0
        if self.visco is not None:
            kin = 0.5 * jnp.dot(self.m, v * v) - dt * dt / 8 * g_inf * jnp.dot(v, st.Kv)
        else:
            kin = 0.5 * jnp.dot(self.m, v * v) - dt * dt / 8 * jnp.dot(v, st.Kv)
        if self.fluid is not None:
            if self.force_mode:
                kin = kin + 0.5 * self.fluid.core_mass * st.vc * st.vc
        elif self.force_mode:
            vc = jnp.sum(v * self.core) / jnp.maximum(jnp.sum(self.core), 1.0)
            kin = kin + 0.5 * self.core_extra * vc * vc
        ub = st.u - 0.5 * dt * v
        Kub = st.Ku - 0.5 * dt * st.Kv
        strain = 0.5 * jnp.dot(ub, Kub)
        arms = fluid = jnp.asarray(0.0)
        if self.visco is not None:
            strain = g_inf * strain
            arms = st.psi_half
        if self.fluid is not None:
            fluid = self.fluid.energy(0.5 * (st.s + st.s_prev))
        return kin, strain, arms, fluid

    def reaction(self, st: State):
        """Internal force vector ``K u_n + C v_{n-1/2}`` (N) (``K (g_inf u + sum h_i)`` when viscoelastic):
        the reaction on constrained DOFs."""
        return self.internal_force(st) + self.alpha * self.m * st.v + self.beta * st.Kv

    def pressure(self, st: State):
        """Fluid gauge pressure (Pa) at ``t_n`` (fluid core only)."""
        return self.fluid.pressure(st.s)
