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

:class:`OscillatorStep` is the per-mode update: a small equinox module of per-mode arrays. A material
with internal variables per mode (e.g. a Prony series) would extend the augmented state in the same way.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from scipy.linalg import expm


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
    """Exact one-step maps of ``m`` damped oscillators.

    ``(q1, v1) = A (q0, v0) + B0 g0 + B1 g1`` per mode, and the step's damping loss and force work
    ``z0^T Qd z0``, ``z0^T Qw z0`` with ``z0 = (q0, v0, ga, gb)`` (:meth:`z0`).

    Attributes
    ----------
    A : (m, 2, 2); B0, B1 : (m, 2)
        Per-mode transition and force-input maps (s, s^2 units folded in).
    Qd, Qw : (m, 4, 4)
        Gramians of the damping dissipation and of the force work.
    hold : str
        ``"linear"`` or ``"constant"``.
    """

    A: jnp.ndarray
    B0: jnp.ndarray
    B1: jnp.ndarray
    Qd: jnp.ndarray
    Qw: jnp.ndarray
    h: float = eqx.field(static=True)
    hold: str = eqx.field(static=True)

    @classmethod
    def build(cls, omega, c, h: float, hold: str = "linear") -> "OscillatorStep":
        """Maps for angular frequencies ``omega`` (m,) (rad/s), damping ``c = 2 zeta omega`` (m,) (1/s), step ``h`` (s)."""
        if hold not in ("linear", "constant"):
            raise ValueError(f"hold must be 'linear' or 'constant', got {hold!r}")
        omega = np.asarray(omega, float)
        c = np.broadcast_to(np.asarray(c, float), omega.shape)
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
        return cls(jnp.asarray(A), jnp.asarray(B0), jnp.asarray(B1), jnp.asarray(sym(Qd)), jnp.asarray(sym(Qw)),
                   float(h), hold)

    def free(self, q, v, g0):
        """End-of-step ``(q, v)`` without the end force ``g1`` (add ``B1 g1``)."""
        q1 = self.A[:, 0, 0] * q + self.A[:, 0, 1] * v + self.B0[:, 0] * g0
        v1 = self.A[:, 1, 0] * q + self.A[:, 1, 1] * v + self.B0[:, 1] * g0
        return q1, v1

    def z0(self, q, v, g0, g1):
        """Augmented start state ``(m, 4)`` of the step for the work / dissipation forms."""
        if self.hold == "linear":
            return jnp.stack([q, v, g0, (g1 - g0) / self.h], axis=-1)
        return jnp.stack([q, v, g1, jnp.zeros_like(g1)], axis=-1)

    def dissipation_and_work(self, q, v, g0, g1):
        """``(damping loss, work of g)`` (J) of the step from ``(q, v)`` with end forces ``g0, g1``."""
        z = self.z0(q, v, g0, g1)
        return jnp.einsum("ki,kij,kj->", z, self.Qd, z), jnp.einsum("ki,kij,kj->", z, self.Qw, z)
