"""Exact time step of damped modal oscillators under a piecewise-linear (or held) force.

Each mode obeys ``q'' + c q' + w^2 q = g(t)`` with ``c = 2 zeta w = alpha + beta w^2`` (Rayleigh
damping is diagonal in the mass-normalised modes). Within a step of length ``h`` the force is

* ``"linear"`` (first-order hold): ``g(t) = g0 + (g1 - g0) t / h``, between the step's end forces;
* ``"constant"`` (zero-order hold of the end force): ``g(t) = g1`` on ``(t_n, t_{n+1}]``.

With the augmented state ``z = (q, q', g, g')`` and the constant generator

    F = [[0, 1, 0, 0], [-w^2, -c, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]],

the motion is ``z(t) = exp(F t) z(0)``: the step is exact for any ``w h`` (no stability limit), and
``w = 0`` (a rigid core) or over-damped modes need no special case. The damping dissipated and the
work of ``g`` over the step are quadratic forms of ``z(0)``,

    D = z0^T (int_0^h E(t)^T c e_1 e_1^T E(t) dt) z0,   W = z0^T (int_0^h E(t)^T sym(e_2 e_1^T) E(t) dt) z0,

``E(t) = exp(F t)``, evaluated exactly with Van Loan's block exponential; so the energy balance of
the bulk closes to round-off and tests the step, not a quadrature.

:class:`OscillatorStep` is the per-mode update: a small equinox module of per-mode arrays. A Prony skin
(:mod:`ridgedyn.physics.viscoelastic`, relaxation ``g(t) = g_inf + sum_i g_i exp(-t / tau_i)`` of the whole
stiffness) extends the state of each mode by its ``n`` internal variables,

    q'' = -w^2 (g_inf q + sum_i h_i) - c q' + g(t),      h_i' = g_i q' - h_i / tau_i,

``x = (q, q', h_1..h_n)``, ``z = (x, g, g')``; the maps then come from
:func:`ridgedyn.physics.viscoelastic.modal_prony_maps` (the same Van Loan integrals, plus the viscous
loss ``sum_i w^2 h_i^2 / (g_i tau_i)``), and ``w`` is the frequency of the instantaneous stiffness.
An elastic skin is the case ``n = 0``.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from scipy.linalg import expm

from ridgedyn.physics.viscoelastic import modal_prony_maps


def _van_loan(F: np.ndarray, Q: np.ndarray, h: float) -> np.ndarray:
    """``int_0^h exp(F^T t) Q exp(F t) dt`` (Van Loan 1978)."""
    n = F.shape[0]
    C = np.zeros((2 * n, 2 * n))
    C[:n, :n] = -F.T
    C[:n, n:] = Q
    C[n:, n:] = F
    E = expm(C * h)
    return E[n:, n:].T @ E[:n, n:]


class OscillatorStep(eqx.Module):
    """Exact one-step maps of ``m`` damped oscillators, each with ``n`` Prony internal variables (``n = 0``: elastic).

    ``x1 = A x0 + B0 g0 + B1 g1`` per mode with ``x = (q, v, h_1..h_n)``, and the step's damping loss,
    viscous loss and force work ``z0^T Qd z0``, ``z0^T Qv z0``, ``z0^T Qw z0`` with ``z0 = (x0, ga, gb)``
    (:meth:`z0`).

    Attributes
    ----------
    A : (m, 2+n, 2+n); B0, B1 : (m, 2+n)
        Per-mode transition and force-input maps (s, s^2 units folded in).
    Qd, Qv, Qw : (m, 4+n, 4+n)
        Gramians of the damping dissipation, of the Maxwell arms' viscous dissipation (0 when elastic)
        and of the force work.
    g_arm : (n,) Prony magnitudes; ``g_inf`` the relaxed fraction (1 when elastic).
    hold : str
        ``"linear"`` or ``"constant"``.
    """

    A: jnp.ndarray
    B0: jnp.ndarray
    B1: jnp.ndarray
    Qd: jnp.ndarray
    Qv: jnp.ndarray
    Qw: jnp.ndarray
    g_arm: jnp.ndarray
    h: jnp.ndarray = eqx.field(converter=jnp.asarray)   # traced: runs that differ in their step share one program
    hold: str = eqx.field(static=True)
    g_inf: float = eqx.field(static=True, default=1.0)

    @property
    def n_visc(self) -> int:
        """Internal variables per mode (Prony terms)."""
        return self.A.shape[1] - 2

    @classmethod
    def build(cls, omega, c, h: float, hold: str = "linear", series=None) -> "OscillatorStep":
        """Maps for angular frequencies ``omega`` (m,) (rad/s), damping ``c = 2 zeta omega`` (m,) (1/s), step ``h`` (s).

        ``series``: a :class:`ridgedyn.physics.viscoelastic.PronySeries` (``omega`` then of the
        instantaneous stiffness), or None for an elastic skin.
        """
        if hold not in ("linear", "constant"):
            raise ValueError(f"hold must be 'linear' or 'constant', got {hold!r}")
        omega = np.asarray(omega, float)
        c = np.broadcast_to(np.asarray(c, float), omega.shape)
        if series is not None:
            mp = modal_prony_maps(series, omega, c, h, hold)
            return cls(*(jnp.asarray(a) for a in (mp.A, mp.B0, mp.B1, mp.Qd, mp.Qv, mp.Qw, series.g)), float(h), hold,
                       float(series.g_inf))
        m = omega.size
        A = np.zeros((m, 2, 2))
        B0 = np.zeros((m, 2))
        B1 = np.zeros((m, 2))
        Qd = np.zeros((m, 4, 4))
        Qw = np.zeros((m, 4, 4))
        e1e2 = np.zeros((4, 4))
        e1e2[1, 2] = e1e2[2, 1] = 0.5
        for k in range(m):
            F = np.zeros((4, 4))
            F[0, 1] = 1.0
            F[1, 0], F[1, 1], F[1, 2] = -omega[k] ** 2, -c[k], 1.0
            F[2, 3] = 1.0
            E = expm(F * h)
            A[k] = E[:2, :2]
            if hold == "linear":
                B0[k] = E[:2, 2] - E[:2, 3] / h
                B1[k] = E[:2, 3] / h
            else:
                B1[k] = E[:2, 2]
            Qd1 = np.zeros((4, 4))
            Qd1[1, 1] = c[k]
            Qd[k] = _van_loan(F, Qd1, h)
            Qw[k] = _van_loan(F, e1e2, h)
        sym = lambda a: 0.5 * (a + np.swapaxes(a, 1, 2))  # noqa: E731
        return cls(jnp.asarray(A), jnp.asarray(B0), jnp.asarray(B1), jnp.asarray(sym(Qd)), jnp.zeros((m, 4, 4)),
                   jnp.asarray(sym(Qw)), jnp.zeros((0,)), float(h), hold, 1.0)

    # The per-mode maps act on a handful of (m,) columns. They are written out as sums of element-wise
    # products (unrolled over the static 2+n or 4+n components) rather than as batched einsums: XLA fuses
    # them into one loop, where the batched (m, k, k) dots cost about 120 us a step on the default mesh.

    def _columns(self, q, v, hm):
        return [q, v] + [hm[:, i] for i in range(self.n_visc)]

    def free(self, q, v, hm, g0):
        """End-of-step ``(q, v, hm)`` without the end force ``g1`` (add ``B1 g1``); ``hm`` (m, n) internal variables."""
        x = self._columns(q, v, hm)
        x1 = [sum(self.A[:, i, j] * xj for j, xj in enumerate(x)) + self.B0[:, i] * g0 for i in range(len(x))]
        h1 = jnp.stack(x1[2:], axis=1) if self.n_visc else jnp.zeros((q.shape[0], 0), q.dtype)
        return x1[0], x1[1], h1

    def z0(self, q, v, hm, g0, g1):
        """Augmented start state of the step for the work / dissipation forms: its ``4+n`` columns (m,)."""
        if self.hold == "linear":
            tail = [g0, (g1 - g0) / self.h]
        else:
            tail = [g1, jnp.zeros_like(g1)]
        return self._columns(q, v, hm) + tail

    @staticmethod
    def _form(Q, z):
        """``sum_k z_k^T Q_k z_k`` for ``Q`` (m, k, k) and the columns ``z`` (k of shape (m,))."""
        terms = [Q[:, i, i] * z[i] * z[i] for i in range(len(z))]
        terms += [(Q[:, i, j] + Q[:, j, i]) * z[i] * z[j] for i in range(len(z)) for j in range(i + 1, len(z))]
        return jnp.sum(sum(terms))

    def losses_and_work(self, q, v, hm, g0, g1):
        """``(damping loss, viscous loss, work of g)`` (J) of the step from ``(q, v, hm)`` with end forces ``g0, g1``."""
        z = self.z0(q, v, hm, g0, g1)
        visc = self._form(self.Qv, z) if self.n_visc else jnp.zeros((), q.dtype)
        return self._form(self.Qd, z), visc, self._form(self.Qw, z)

    def stored(self, omega, q, v, hm):
        """``(kinetic, elastic, arms)`` (J): ``1/2 v^2``, ``1/2 w^2 g_inf q^2``, ``1/2 w^2 sum h^2 / g``, summed over modes."""
        w2 = omega ** 2
        arms = 0.5 * jnp.sum(w2[:, None] * hm * hm / self.g_arm) if self.n_visc else jnp.zeros(())
        return 0.5 * jnp.dot(v, v), 0.5 * self.g_inf * jnp.dot(w2, q * q), arms

    def stress_coordinates(self, q, hm):
        """``g_inf q + sum_i h_i`` (m,): the modal coordinates the stresses (and reactions) follow."""
        return self.g_inf * q + jnp.sum(hm, axis=1)
