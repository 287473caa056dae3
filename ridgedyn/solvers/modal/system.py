"""The modal system (JAX): state, one step (exact modal update + contact solve), energies.

Displacements are ``u = T (Phi q + Psi f_L)``: modal coordinates ``q`` (mass-normalised) plus the
quasi-static residual response ``Psi f_L`` of the truncated modes to the loads ``f_L`` on the load
DOFs (contact candidates' ``x`` then ``y`` DOFs, then the rigid core in force mode). One step:

1. free modal motion over the step from the start forces (:meth:`OscillatorStep.free`);
2. the candidates' end displacements are ``u_free + W f`` with
   ``W = Phi_c diag(b1) Phi_c^T + G_cc`` (``b1`` the modes' response to their end force);
   :func:`ridgedyn.solvers.modal.contact.solve` finds the end forces;
3. the modes receive the end forces; energies and works are booked exactly.

Energies. Kinetic ``1/2 |q'|^2`` (the core's mass is in the modal mass), strain
``1/2 sum w^2 q^2 + 1/2 f_L.G f_L`` (modes plus residual); damping loss and the work of the loads
on the body (``body_work``) from the step's exact quadratic forms plus the change of the
residual energy. ``external_work`` books the surface's work with the step-end forces as the explicit
solver does (``Ft ds - Fn dy``, plus the core force's work), ``friction_dissipated`` is
``-Ft (dx - ds)``; their difference from ``body_work`` is the ``impact_dissipated`` of the
constraint (end-force work against the linear-in-time force of the step), so
``E + D_damp + D_fric + D_impact - W_ext - E0`` tests the bulk update to round-off.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ridgedyn.physics.contact import SLIP, FrictionLaw, sliding_normal_work, stick_tally
from ridgedyn.physics.scan import LoadProtocol, ScanProtocol
from ridgedyn.physics.surfaces import Surface

from ridgedyn.solvers.modal import contact, dense, slots
from ridgedyn.solvers.modal.creep import ResidualCreep
from ridgedyn.solvers.modal.fluid import FluidCoupling
from ridgedyn.solvers.modal.stepping import OscillatorStep


class ModalState(eqx.Module):
    """State after step ``n``.

    Attributes
    ----------
    n : int step index; ``q, v`` (m,) modal displacements and velocities; ``hm`` (m, n_visc) the modes'
        Prony internal variables (n_visc = 0 for an elastic skin).
    fL : (nL,) load-DOF forces at the step end (N); ``dfL`` (nL,) their rate over the last step (N/s).
    k, Gk : (n_visc, nL) the residual's internal variables (N) and their images ``G k`` (m)
        (:mod:`ridgedyn.solvers.modal.creep`; the effective load is :meth:`ModalSystem.effective_load`);
        ``Gf`` (nL,) ``G f_L`` (m); ``dfE`` (nL,) the effective load's rate over the last step (N/s).
    uc : (2n,) the candidates' displacements ``(ux, uy)`` at the step end (m); ``g`` (m,) the modal
        load ``Phi_L^T f_L`` (N / sqrt(kg)): carried so that a step needs no product to recover them.
    fn, ft, cstate, slip : (nc,) contact forces (N), states, slip rates (m/s) of every contact node.
    resid : float, the contact solve's residual max |R| (N); ``iters`` its Newton iterations plus 1000 x
        the LU factorisations among them.
    jinv, pattern, slope : the contact Jacobian's inverse, and the contact pattern and slopes it belongs to
        (over the slots, :mod:`ridgedyn.solvers.modal.slots`, when the solve has fewer slots than candidates).
    slot : (M,) int, the candidate each slot holds (``n`` for an empty one), ``wslot`` (2M, 2M) the step operator
        between the slots' unknowns, and ``lslot`` (2M, nL + m + 1) their load rows (:meth:`ModalSystem.slot_rows`);
        ``(0,)``, ``(0, 0)`` and ``(0, 0)`` when every candidate is solved.
    w_damp, w_visc, w_fric, w_ext, w_contact : accumulated works (J): Rayleigh and viscous losses,
        friction, external and body work; ``e0`` initial energy; ``arms0`` the Maxwell arms' initial
        stored energy (the work on the arms is their stored energy less ``arms0`` plus ``w_visc``); ``bad_step``.
    pen_other : float, ``max (y - y_s)`` (m) over the contact nodes outside the candidates at the last step that
        checked them (every ``reach_every`` steps: the sampled ones), -1 before any check; a positive value stops
        the run. The sampler's penetration takes it for those nodes instead of reading their rows again.
    n_stick, n_onset : int, node-steps in stick and stick onsets up to step ``n``
        (:func:`ridgedyn.physics.contact.stick_tally`).
    """

    n: jnp.ndarray
    q: jnp.ndarray
    v: jnp.ndarray
    hm: jnp.ndarray
    fL: jnp.ndarray
    dfL: jnp.ndarray
    k: jnp.ndarray
    Gk: jnp.ndarray
    Gf: jnp.ndarray
    dfE: jnp.ndarray
    uc: jnp.ndarray
    g: jnp.ndarray
    fn: jnp.ndarray
    ft: jnp.ndarray
    cstate: jnp.ndarray
    slip: jnp.ndarray
    resid: jnp.ndarray
    iters: jnp.ndarray
    jinv: jnp.ndarray
    pattern: jnp.ndarray
    slope: jnp.ndarray
    slot: jnp.ndarray
    wslot: jnp.ndarray
    lslot: jnp.ndarray
    w_damp: jnp.ndarray
    w_visc: jnp.ndarray
    w_fric: jnp.ndarray
    w_ext: jnp.ndarray
    w_contact: jnp.ndarray
    e0: jnp.ndarray
    arms0: jnp.ndarray
    bad_step: jnp.ndarray
    pen_other: jnp.ndarray
    n_stick: jnp.ndarray
    n_onset: jnp.ndarray


#: an output sample whose contact residual exceeds this fraction of the contact forces (or of the run's
#: force scale, whichever is larger) stops the run. It is judged on the steps that are sampled (the
#: residual a run reports), not on every step: the first touch of a smooth skin on the fluid core, all
#: nodes at once at near-zero force, leaves 1e-4 to 1e-2 of the load on one step (Coulomb or
#: sub-linear), from which the next steps recover to below 1e-9; a diverging solve stays at 1e-2 and more
NONCONVERGED = 1e-3


class ModalSystem(eqx.Module):
    """Everything the modal step needs.

    Attributes
    ----------
    stepper : OscillatorStep; ``creep`` : ResidualCreep (the identity map for an elastic skin).
    omega : (m,) rad/s; ``phi_L`` (nL, m) and its transpose ``phi_Lt`` (m, nL), stored apart so that both
        products read a row-major matrix (XLA otherwise transposes ``phi_L`` on every step); ``G`` (nL, nL)
        residual flexibility (m/N).
    W : (2n, 2n) step operator of the candidates (m/N): ``Phi_c diag(b1) Phi_c^T + gamma G_cc``.
    cand : int (n,) contact-node indices of the candidates; ``other_y_q, other_y_f`` rows giving the
        y-displacement of the remaining contact nodes (reach check); ``other`` their indices.
    X0, Y0 : (nc,) reference positions of every contact node (m).
    fluid : FluidCoupling or None (a rigid core); ``force_mode`` (static): the core carries a prescribed force.
    reach_every : int, the steps between checks that no node outside the candidates touches (a
        first touch is flagged as a bad step at the first check after it: the output sample holding it).
    grip : (n,) float or None, a factor on each candidate's friction coefficient: 0 for a node whose
        x-DOF a side wall holds (the end nodes of a smooth skin on the fluid core, which cannot slide:
        the wall, not the skin, takes their tangential load), 1 elsewhere; None: 1 everywhere.
    inverse_dtype : str (static), the precision of the carried contact inverse (:data:`contact.INVERSE_DTYPES`).
    slots : int (static), the candidates the contact solve holds at once (:mod:`ridgedyn.solvers.modal.slots`);
        0 (or ``n_cand``) solves every candidate.
    force_scale : float, the run's force scale (N) against which an unconverged contact residual
        is judged when the contact forces are still smaller (the first touch): the prescribed load in
        force control, the force that presses one node by the indentation otherwise.
    Load columns: candidates' x, candidates' y, the core (force mode), the fluid (fluid core).
    """

    stepper: OscillatorStep
    creep: ResidualCreep
    omega: jnp.ndarray
    phi_L: jnp.ndarray
    phi_Lt: jnp.ndarray
    G: jnp.ndarray
    W: jnp.ndarray
    cand: jnp.ndarray
    other: jnp.ndarray
    other_y_q: jnp.ndarray
    other_y_f: jnp.ndarray
    X0: jnp.ndarray
    Y0: jnp.ndarray
    apex_y: jnp.ndarray = eqx.field(converter=jnp.asarray)
    dt: jnp.ndarray = eqx.field(converter=jnp.asarray)
    surface: Surface
    scan: ScanProtocol
    load: LoadProtocol
    law: FrictionLaw
    blowup_factor: jnp.ndarray = eqx.field(converter=jnp.asarray)
    fluid: FluidCoupling | None
    force_mode: bool = eqx.field(static=True)
    tol: float = eqx.field(static=True)
    max_iter: int = eqx.field(static=True)
    reach_every: jnp.ndarray = eqx.field(converter=jnp.asarray, default=1)     # traced, as the steps a sample are
    grip: jnp.ndarray | None = None
    force_scale: jnp.ndarray = eqx.field(converter=jnp.asarray, default=0.0)
    inverse_dtype: str = eqx.field(static=True, default="float64")
    slots: int = eqx.field(static=True, default=0)

    @property
    def slotted(self) -> bool:
        """Whether the contact solve runs on fewer slots than candidates."""
        return 0 < self.slots < self.n_cand

    @property
    def n_cand(self) -> int:
        return self.cand.shape[0]

    @property
    def n_core(self) -> int:
        return int(self.force_mode)

    def fluid_energy(self, st: ModalState):
        """Energy stored in the fluid (J); 0 on a rigid core."""
        return self.fluid.energy(st.fL[-1]) if self.fluid is not None else jnp.zeros(())

    def level(self, t):
        """Height (m) of the surface reference line (apex level minus the indentation)."""
        if self.force_mode:
            return jnp.asarray(self.apex_y)
        return self.apex_y - self.load.value(t)

    def core_force(self, t):
        """``(n_core,)`` upward force (N) on the core."""
        if self.force_mode:
            return jnp.reshape(self.load.value(t), (1,))
        return jnp.zeros((0,))

    def initial_state(self, q0=None, v0=None) -> ModalState:
        """Rest, or modal displacements ``q0`` / velocities ``v0`` (m,), applied suddenly (the Prony arms
        start at ``h_i = g_i q0``, as the explicit solver's)."""
        m = self.omega.shape[0]
        nc = self.X0.shape[0]
        nv = self.stepper.n_visc
        q = jnp.zeros(m) if q0 is None else jnp.asarray(q0, jnp.float64)
        v = jnp.zeros(m) if v0 is None else jnp.asarray(v0, jnp.float64)
        hm = q[:, None] * self.stepper.g_arm[None, :]
        fL = jnp.concatenate([jnp.zeros(2 * self.n_cand), self.core_force(0.0), jnp.zeros(int(self.fluid is not None))])
        if self.fluid is not None:   # the pressure of the initial volume change: p0 = -kappa s0, s0 = phi_s q0 + G_s f_L
            s_known = self.phi_L[-1] @ q + self.G[-1, :-1] @ fL[:-1]
            fL = fL.at[-1].set(-self.fluid.kappa * s_known / (1.0 + self.fluid.kappa * self.G[-1, -1]))
        Gf = self.G @ fL
        k = self.creep.g[:, None] * fL[None, :]
        Gk = self.creep.g[:, None] * Gf[None, :]
        z = jnp.zeros(nc)
        zero = jnp.zeros(())   # strongly typed, as the step's outputs: one compilation per chunk shape
        dtype = jnp.dtype(self.inverse_dtype)
        if self.slotted:
            jinv, pat, slope, slot, wslot, lslot = slots.initial_factor(self.n_cand, self.slots, dtype, self.slot_row_width)
        else:
            (jinv, pat, slope), slot, wslot = contact.initial_factor(self.W, dtype), jnp.zeros(0, jnp.int32), jnp.zeros((0, 0))
            lslot = jnp.zeros((0, 0))
        uL = self.phi_L @ q + Gf
        s = ModalState(jnp.asarray(0, jnp.int64), q, v, hm.reshape(m, nv), fL, jnp.zeros_like(fL), k, Gk, Gf,
                       jnp.zeros_like(fL), uL[:2 * self.n_cand], self.phi_Lt @ fL, z, z,
                       jnp.zeros(nc, jnp.int32), z, zero, jnp.asarray(0, jnp.int32), jinv, pat, slope, slot, wslot, lslot,
                       zero, zero, zero, zero, zero, zero, zero, jnp.asarray(-1, jnp.int64), zero - 1.0,
                       jnp.asarray(0, jnp.int64), jnp.asarray(0, jnp.int64))
        _, _, arms = self.energy_parts(s)
        return eqx.tree_at(lambda a: (a.e0, a.arms0), s, (self.energy(s)[2], arms))

    def effective_load(self, st: ModalState):
        """The residual's effective load ``f_E`` (nL,) (N): ``f_L`` itself for an elastic skin."""
        return self.creep.effective(st.fL, st.k)

    def candidate_positions(self, st: ModalState):
        """``(x, y)`` (n,) of the contact candidates at ``t_n`` (m), from the state's step-end displacements ``uc``."""
        n = self.n_cand
        return self.X0[self.cand] + st.uc[:n], self.Y0[self.cand] + st.uc[n:]

    def load_displacement(self, st: ModalState):
        """Displacements (m) of the load DOFs: ``Phi_L q + G f_E``."""
        return self.phi_L @ st.q + self.creep.effective(st.Gf, st.Gk)

    def step(self, st: ModalState) -> ModalState:
        dt = self.dt
        n = self.n_cand
        cr = self.creep
        t0, t1 = st.n * dt, (st.n + 1) * dt
        b1q, b1v, b1h = self.stepper.B1[:, 0], self.stepper.B1[:, 1], self.stepper.B1[:, 2:]
        g0 = st.g
        q1f, v1f, h1f = self.stepper.free(st.q, st.v, st.hm, g0)
        fcore = self.core_force(t1)
        core = slice(2 * n, 2 * n + self.n_core)
        phi_core, G_core = self.phi_L[core], self.G[:, core]
        gcore = phi_core.T @ fcore
        Gr0 = cr.free(st.Gk, st.Gf)        # the residual's creep without the end force, G r0
        free_L = self.phi_L @ (q1f + b1q * gcore) + Gr0 + cr.gamma * (G_core @ fcore)   # every load, no unknown force
        u_free = free_L[:2 * n]
        if self.fluid is not None:          # the pressure eliminated: a rank-one, constant change of W
            u_free = u_free - self.fluid.c * self.fluid.Wc * free_L[-1]
        X0c, Y0c = self.X0[self.cand], self.Y0[self.cand]
        x_prev, y_prev = self.candidate_positions(st)
        s0, s1 = self.scan.position(t0), self.scan.position(t1)
        prev = st.cstate[self.cand]
        mu = jnp.where(prev == SLIP, self.law.mu_slip(st.slip[self.cand]), self.law.mu_static)
        if self.grip is not None:
            mu = mu * self.grip
        # warm start: the forces extrapolated linearly from the last two steps (the answer does not depend on it)
        ft_w = st.fL[:n] + dt * st.dfL[:n]
        fn_w = jnp.maximum(-(st.fL[n:2 * n] + dt * st.dfL[n:2 * n]), 0.0)
        args = (self.W, u_free, X0c, Y0c, x_prev, self.level(t1), s1, s1 - s0, self.surface.height, self.law, mu,
                ft_w, fn_w)
        if self.slotted:
            *res, factor, (Gfc, gc) = slots.solve(*args, (st.jinv, st.pattern, st.slope, st.slot, st.wslot, st.lslot),
                                                  self.tol, self.max_iter, slots.SlotLoad(self.slot_rows, self.slot_product))
        else:
            *res, factor = contact.solve(*args, (st.jinv, st.pattern, st.slope), self.tol, self.max_iter)
        ft, fn, ux, uy, cst, resid, iters, n_lu = res
        jinv, pat, slope = factor[:3]
        slot, wslot, lslot = factor[3:] if self.slotted else (st.slot, st.wslot, st.lslot)
        fc = jnp.concatenate([ft, -fn])
        p1 = (-self.fluid.c * (free_L[-1] + self.fluid.Wc @ fc))[None] if self.fluid is not None else jnp.zeros(0)
        fL1 = jnp.concatenate([fc, fcore, p1])
        if self.slotted:   # the contact solve's last product: G and Phi_L^T of the contact forces, plus the rest
            rest = fL1[2 * n:]     # the core and the fluid: columns read with a stride, 2 of 1722 on the fingertip
            g1, Gf1 = gc + self.phi_Lt[:, 2 * n:] @ rest, Gfc + self.G[:, 2 * n:] @ rest
        else:
            g1, Gf1 = self.phi_Lt @ fL1, self.G @ fL1
        q1, v1, hm1 = q1f + b1q * g1, v1f + b1v * g1, h1f + b1h * g1[:, None]
        k1, Gk1 = cr.advance(st.k, st.fL, fL1), cr.advance(st.Gk, st.Gf, Gf1)
        fE1 = cr.gamma * fL1 + cr.free(st.k, st.fL)
        damp, visc_m, work = self.stepper.losses_and_work(st.q, st.v, st.hm, g0, g1)
        visc_r = cr.loss(st.k, st.Gk, st.fL, st.Gf, fL1, Gf1)
        fE0 = self.effective_load(st)
        (el0, arm0), (el1, arm1) = self._residual_energy(fE0, st.k, st.Gf, st.Gk), self._residual_energy(fE1, k1, Gf1, Gk1)
        w_body = work + (el1 + arm1 - el0 - arm0) + visc_r      # modes (exact forms) plus the residual's intake
        if self.fluid is not None:   # the fluid is part of the system: its energy change, not its work on the skin
            w_body = w_body + self.fluid.energy(fL1[-1]) - self.fluid.energy(st.fL[-1])
        visc = visc_m + visc_r
        dx = X0c + ux - x_prev
        dy = Y0c + uy - y_prev
        w_fric = st.w_fric - jnp.dot(ft, dx - (s1 - s0))
        w_ext = st.w_ext + jnp.sum(ft) * (s1 - s0) - jnp.dot(fn, dy)
        if self.law.frame == "surface":   # the normal force's work along the tilted slip is sliding's
            shared = sliding_normal_work(prev, cst, fn, dy, self.level(t1) - self.level(t0))
            w_fric, w_ext = w_fric + shared, w_ext + shared
        if self.force_mode:
            core_u = lambda q, fE: self.phi_L[core] @ q + self.G[core] @ fE  # noqa: E731
            w_ext = w_ext + jnp.dot(0.5 * (st.fL[core] + fcore), core_u(q1, fE1) - core_u(st.q, fE0))
        nc = self.X0.shape[0]
        slip_rate = jnp.where(cst == SLIP, jnp.abs(dx - (s1 - s0)) / dt, 0.0)
        full = lambda a, dtype=None: jnp.zeros(nc, a.dtype if dtype is None else dtype).at[self.cand].set(a)  # noqa: E731
        new = ModalState(st.n + 1, q1, v1, hm1, fL1, (fL1 - st.fL) / dt, k1, Gk1, Gf1, (fE1 - fE0) / dt,
                         jnp.concatenate([ux, uy]), g1, full(fn), full(ft), full(cst), full(slip_rate),
                         resid, (iters + 1000 * n_lu).astype(jnp.int32), jinv, pat, slope, slot, wslot, lslot, st.w_damp + damp,
                         st.w_visc + visc, w_fric, w_ext, st.w_contact + w_body, st.e0, st.arms0, st.bad_step,
                         st.pen_other, *(a + b for a, b in zip((st.n_stick, st.n_onset), stick_tally(prev, cst))))
        # contact nodes outside the candidate set must stay clear of the surface (checked every `reach_every` steps,
        # the sampled ones: on the fingertip the check reads a 16 MB matrix, 1 ms; the sampler reuses its result)
        def reach(_):
            y_o = self.Y0[self.other] + self.other_y_q @ q1 + self.other_y_f @ fE1
            x_o = self.X0[self.other]
            return jnp.max(y_o - (self.level(t1) - self.surface.height(x_o - s1)), initial=-1.0)

        sampled = (st.n + 1) % self.reach_every == 0
        pen_o = dense.when(sampled, reach, jnp.asarray(-1.0))
        faults = self._faults(st.n + 1, v1, st.e0, w_ext, pen_o, resid, jnp.sum(fn))
        bad = faults[0] | faults[1] | faults[2]
        return eqx.tree_at(lambda a: (a.bad_step, a.pen_other), new,
                           (jnp.where((st.bad_step < 0) & bad, st.n + 1, st.bad_step), jnp.where(sampled, pen_o, st.pen_other)))

    def _faults(self, n, v, e0, w_ext, pen_o, resid, load):
        """``(energy, reach, unconverged)`` of step ``n`` (bools): the kinetic energy of ``v`` NaN/inf or above
        ``blowup_factor`` times the energy put in; a node outside the candidates into the surface (``pen_o > 0``, m);
        the contact residual ``resid`` (N) NaN/inf, or, at an output sample, above :data:`NONCONVERGED` of the
        ``load`` (N) or of the run's force scale (dynamic.modal_max_iter reached far from the tolerance: a failure,
        not a result)."""
        ke = 0.5 * jnp.dot(v, v)
        bound = self.blowup_factor * (e0 + jnp.abs(w_ext)) + 1e-300
        sampled = n % self.reach_every == 0
        unconverged = ~jnp.isfinite(resid) | (sampled & (resid > NONCONVERGED * jnp.maximum(load, self.force_scale + 1e-30)))
        return ~jnp.isfinite(ke) | (ke > bound), pen_o > 0, unconverged

    def failure(self, st: ModalState) -> dict:
        """What stopped a run at its bad step, read off the state frozen there (the chunk runner stops stepping):
        ``energy``, ``reach`` and ``unconverged`` (bools, the tests of the step itself, :meth:`_faults`), with the
        numbers behind them: ``pen_other`` (m, how far the node outside the candidates went into the surface),
        ``resid`` (N, the contact residual) and ``load`` (N, the contact load or the run's force scale)."""
        load = jnp.sum(st.fn)
        energy, reach, unconverged = (bool(a) for a in self._faults(st.n, st.v, st.e0, st.w_ext, st.pen_other,
                                                                    st.resid, load))
        return {"energy": energy, "reach": reach, "unconverged": unconverged, "pen_other": float(st.pen_other),
                "resid": float(st.resid), "load": max(float(load), float(self.force_scale))}

    @property
    def slot_row_width(self) -> int:
        """Columns of a slot unknown's load row (:meth:`slot_rows`): ``nL`` of ``G``, ``m`` of the modes, 1 fluid."""
        return self.G.shape[0] + self.omega.shape[0] + 1

    def slot_rows(self, idx):
        """The load rows (2M, nL + m + 1) of the candidate unknowns ``idx`` (2M,) (``2n``: an empty slot, a zero row):
        ``[G_i, Phi_L,i, Wc_i]``, the rows of the residual flexibility, of the modes at the load DOFs and of the
        fluid's pressure response (0 on a rigid core). ``G`` is symmetric, so ``f^T`` times these rows is
        ``(G f, Phi_L^T f, Wc . f)`` for forces ``f`` on those unknowns only (:meth:`slot_product`)."""
        n2 = 2 * self.n_cand
        ok = idx < n2
        i = jnp.minimum(idx, n2 - 1)
        wc = self.fluid.Wc[i] if self.fluid is not None else jnp.zeros(i.shape[0])
        rows = jnp.concatenate([self.G[i], self.phi_L[i], wc[:, None]], axis=1)
        return jnp.where(ok[:, None], rows, 0.0)

    def slot_product(self, fP, rows):
        """``(W f, (G f, Phi_L^T f))`` for the slots' forces ``fP`` (2M,) (N) with their load rows ``rows``
        (:meth:`slot_rows`); ``f`` (nL,) is their load vector.

        ``W = Phi_c diag(b1) Phi_c^T + gamma G_cc`` less the fluid's rank-one term: one pass over the slots' rows
        (13 MB on the fingertip preset's 430 slots) and one product with the candidates' modes, where the dense
        ``W`` would take a pass over itself and the bulk update another over ``G`` (24 MB each); the bulk update
        then reuses both by-products of the final forces.
        """
        nL, m, n2 = self.G.shape[0], self.omega.shape[0], 2 * self.n_cand
        y = fP @ rows
        Gf, g = y[:nL], y[nL:nL + m]
        u = self.phi_L[:n2] @ (self.stepper.B1[:, 0] * g) + self.creep.gamma * Gf[:n2]
        if self.fluid is not None:
            u = u - self.fluid.c * self.fluid.Wc * y[-1]
        return u, (Gf, g)

    def _residual_energy(self, fE, k, Gf, Gk):
        """``(elastic, arms)`` (J) stored in the residual flexibility."""
        return self.creep.stored(fE, self.creep.effective(Gf, Gk), k, Gk)

    def energy_parts(self, st: ModalState):
        """``(kinetic, elastic, arms)`` (J) at ``t_n``: modes plus residual (elastic includes the fluid's energy)."""
        kin, el, arms = self.stepper.stored(self.omega, st.q, st.v, st.hm)
        el_r, arms_r = self._residual_energy(self.effective_load(st), st.k, st.Gf, st.Gk)
        return kin, el + el_r + self.fluid_energy(st), arms + arms_r

    def energy(self, st: ModalState):
        """``(kinetic, strain, total)`` (J) at ``t_n``; ``strain`` includes the Maxwell arms' stored energy."""
        kin, el, arms = self.energy_parts(st)
        return kin, el + arms, kin + el + arms
