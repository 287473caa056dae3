"""Per-sample outputs of the modal solver: the explicit solver's variables, plus the contact solve's residual.

An output sample reads observation rows: ``u_obs = obs_q q + obs_f f_E`` (modal part plus residual
field). On the fingertip the rows of every contact node's ``x`` and ``y`` would be most of them (4002 of
4067 rows, 56 MB of ``obs_f``), and they serve only the penetration. The candidates' displacements are
already in the state (``uc``, the contact solve's step-end displacements), and the other contact nodes'
clearance was computed by the step's reach check on the same (sampled) step (``pen_other``), so the
sampler reads none of them: only a small tail of rows (reactions, probes, core) that a Prony skin
evaluates on both the displacement and the stress coordinates.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ridgedyn.solvers.modal.system import ModalState, ModalSystem


class ModalSampler(eqx.Module):
    """Outputs of one sample of a :class:`~ridgedyn.solvers.modal.system.ModalSystem` state.

    Attributes
    ----------
    tail_q : (4 + 3 n_probe + 1, m); tail_f : (4 + 3 n_probe + 1, nL)
        The remaining rows: base-y stiffness reaction, base-y mass row, base-sensor stiffness reaction,
        its mass row, probes (sxx, syy, sxy each), core displacement.
    tail_stress : (4 + 3 n_probe + 1,) bool
        The tail rows that follow the stress (reactions, probes: ``K (g_inf u + sum_i h_i)`` of a Prony
        skin) rather than the displacement.
    area, patch_area : float (m^2); alpha (1/s), beta (s) : Rayleigh coefficients of the reactions.
    field_q, field_f : (nf, m), (nf, nL) or None, the displacement-field rows.
    nc, n_probe : int (static), contact nodes and probes.
    """

    tail_q: jnp.ndarray
    tail_f: jnp.ndarray
    tail_stress: jnp.ndarray
    area: jnp.ndarray
    patch_area: jnp.ndarray
    alpha: jnp.ndarray
    beta: jnp.ndarray
    field_q: jnp.ndarray | None
    field_f: jnp.ndarray | None
    nc: int = eqx.field(static=True)
    n_probe: int = eqx.field(static=True)

    @classmethod
    def from_rows(cls, obs_q, obs_f, stress, area, patch_area, alpha, beta, field_q=None, field_f=None,
                  n_probe: int = 0) -> "ModalSampler":
        """From the whole observation matrices.

        Parameters
        ----------
        obs_q : (no, m); obs_f : (no, nL)
            Rows in the order contact x (nc), contact y (nc), then the tail (see the attributes).
        stress : (no,) bool, the rows that follow the stress.
        """
        obs_q, obs_f, stress = np.asarray(obs_q), np.asarray(obs_f), np.asarray(stress, bool)
        nc = (obs_q.shape[0] - 4 - 3 * n_probe - 1) // 2
        tail = slice(2 * nc, None)
        if stress[:2 * nc].any():
            raise ValueError("the contact-node rows must follow the displacement")
        f = lambda a: None if a is None else jnp.asarray(a)  # noqa: E731
        return cls(jnp.asarray(obs_q[tail]), jnp.asarray(obs_f[tail]),
                   jnp.asarray(stress[tail]), jnp.asarray(area), jnp.asarray(patch_area), jnp.asarray(alpha),
                   jnp.asarray(beta), f(field_q), f(field_f), int(nc), int(n_probe))

    def _tail(self, sys: ModalSystem, st: ModalState):
        """The tail rows' values (reactions, probes, core) and the four reaction rows' rates."""
        fE = sys.effective_load(st)
        ou = self.tail_q @ st.q + self.tail_f @ fE
        if sys.stepper.n_visc:
            ou_s = self.tail_q @ sys.stepper.stress_coordinates(st.q, st.hm) + self.tail_f @ st.fL
            ou = jnp.where(self.tail_stress, ou_s, ou)
        # velocities only of the four reaction rows (their damping terms)
        ov = self.tail_q[:4] @ st.v + self.tail_f[:4] @ st.dfE
        return ou, ov

    def signals(self, sys: ModalSystem, st: ModalState) -> dict:
        """The :data:`ridgedyn.solvers.sampling.SIGNALS` of ``st``: pressure, base-sensor pressure (Pa), normal and
        friction force (N), core position (m), probe stresses (n_probe,) (Pa)."""
        ou, ov = self._tail(sys, st)
        react = ou[0] + self.beta * ov[0] + self.alpha * ov[1]
        preact = ou[2] + self.beta * ov[2] + self.alpha * ov[3]
        sig = ou[4:4 + 3 * self.n_probe].reshape(self.n_probe, 3)
        return dict(pressure=st.fL[-1] if sys.fluid is not None else react / self.area,
                    base_sensor_pressure=preact / self.patch_area, normal_force=jnp.sum(st.fn),
                    friction_force=jnp.sum(st.ft), core_position=ou[-1],
                    probe_sxx=sig[:, 0], probe_syy=sig[:, 1], probe_sxy=sig[:, 2])

    #: the state's fields the signals read, every one of them linearly
    LINEAR_FIELDS = ("q", "v", "hm", "fL", "k", "dfE", "fn", "ft")

    def integrand(self, sys: ModalSystem, st: ModalState) -> dict:
        """What an interval mean integrates over the steps (:mod:`ridgedyn.solvers.sampling`): the state's fields
        that the signals read (:data:`LINEAR_FIELDS`), all linearly, so that the signals of their mean are the mean
        of the signals; summing them costs a few vector additions a step where the signals' rows would cost 8 %
        of the step on the default mesh."""
        return {name: getattr(st, name) for name in self.LINEAR_FIELDS}

    def signals_of(self, sys: ModalSystem, st: ModalState, integral: dict) -> dict:
        """The signals of an interval mean of :meth:`integrand`: :meth:`signals` of ``st`` with those fields."""
        mean = eqx.tree_at(lambda a: tuple(getattr(a, n) for n in self.LINEAR_FIELDS), st,
                           tuple(integral[n] for n in self.LINEAR_FIELDS))
        return self.signals(sys, mean)

    def __call__(self, sys: ModalSystem, st: ModalState) -> dict:
        t = st.n * sys.dt
        x, y = sys.candidate_positions(st)
        shift = sys.scan.position(t)
        ys = sys.level(t) - sys.surface.height(x - shift)
        kin, el, arms = sys.energy_parts(st)
        strain = el + arms
        out = dict(
            **self.signals(sys, st),
            contact_fn=st.fn, contact_ft=st.ft, contact_state=st.cstate.astype(jnp.int8),
            surface_position=shift, kinetic=kin, strain=strain,
            damping_dissipated=st.w_damp, friction_dissipated=st.w_fric, external_work=st.w_ext,
            body_work=st.w_contact, impact_dissipated=st.w_ext - st.w_fric - st.w_contact,
            penetration=jnp.maximum(jnp.max(y - ys, initial=st.pen_other), 0.0),
            solver_residual=st.resid, solver_iterations=st.iters % 1000, solver_factorizations=st.iters // 1000,
            stick_node_steps=st.n_stick, stick_onsets=st.n_onset)
        if sys.fluid is not None:
            out.update(fluid_energy=sys.fluid_energy(st))
        if sys.stepper.n_visc:
            out.update(viscous_dissipated=st.w_visc, viscous_work=arms - st.arms0 + st.w_visc, viscous_stored=arms)
        if self.field_q is not None:
            fE = sys.effective_load(st)
            out.update(field_u=self.field_q @ st.q + self.field_f @ fE,
                       field_v=self.field_q @ st.v + self.field_f @ st.dfE)
        return out
