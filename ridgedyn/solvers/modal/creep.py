"""Creep of the residual (truncated-mode) flexibility of a Prony skin: exact step and energies.

The truncated modes respond quasi-statically. Each truncated mode ``k`` of a Prony skin
(relaxation ``g(t) = g_inf + sum_i g_i exp(-t / tau_i)`` of the instantaneous stiffness) obeys

    w_k^2 (g_inf q_k + sum_i h_ik) = phi_Lk . f,       h_ik' = g_i q_k' - h_ik / tau_i,

the same scalar law for every ``k``. Summed over the truncated modes, the residual displacement of
the load DOFs is therefore ``u_r = G f_E``, with ``G`` the (instantaneous) residual flexibility and
``f_E`` (nL,) an *effective load*: the load seen through the creep compliance, with force-like
internal variables ``k_i`` (n, nL),

    g_inf f_E + sum_i k_i = f,        k_i' = g_i f_E' - k_i / tau_i

(``G k_i`` are the residual's own internal variables). An elastic skin has ``n = 0`` and ``f_E = f``.
The residual's stress is that of ``g_inf u_r + sum_i G k_i = G f``: the instantaneous load.

Step with the end force held (the force jumps to ``f1`` at the step start, then stays constant). At
the jump the dashpots are rigid: ``f_E`` jumps by ``df = f1 - f0`` and ``k_i`` by ``g_i df``. Then,
at constant ``f``, ``k' = F k`` with the ``n x n`` generator ``F = -(I - g 1^T) diag(1 / tau)`` (the
same for every load component), so with ``E = exp(F dt)``

    k1 = E (k0 + g df),       f_E1 = gamma f1 + r0,
    gamma = (1 - 1^T E g) / g_inf,      r0 = -1^T E (k0 - g f0) / g_inf,

``gamma(0) = 1`` and ``gamma(inf) = 1 / g_inf``: the step compliance of the residual is ``gamma G``.

Energies. Stored: ``1/2 g_inf f_E.G f_E + sum_i k_i.G k_i / (2 g_i)``. Dissipated over the step:
``sum_ab Qr_ab k_a(0+).G k_b(0+)`` with the Van Loan Gramian
``Qr = int_0^dt E(t)^T diag(1 / (g tau)) E(t) dt`` (from a Lyapunov equation; a dashpot of arm ``i`` carries the force
``G^-1 h_i`` at the rate ``h_i / (g_i tau_i)``).
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov


def generator(g, tau) -> np.ndarray:
    """``F = -(I - g 1^T) diag(1 / tau)`` (n, n) (1/s): ``k' = F k`` at constant load."""
    g, tau = np.asarray(g, float), np.asarray(tau, float)
    return -(np.eye(g.size) - np.outer(g, np.ones(g.size))) @ np.diag(1.0 / tau)


class ResidualCreep(eqx.Module):
    """Exact step maps of the residual flexibility's creep (see the module docstring).

    Attributes
    ----------
    E : (n, n) ``exp(F dt)``; ``g`` (n,) Prony magnitudes; ``g_inf`` the relaxed fraction.
    gamma : float
        Step compliance factor: the end residual displacement is ``G (gamma f1 + r0)``.
    Qr : (n, n)
        Gramian of the viscous loss over a step (dimensionless; the loss is ``sum Qr_ab k_a.G k_b``, J).
    """

    E: jnp.ndarray
    g: jnp.ndarray
    Qr: jnp.ndarray
    g_inf: float = eqx.field(static=True)
    gamma: float = eqx.field(static=True)

    @classmethod
    def build(cls, series, dt: float) -> "ResidualCreep":
        """Maps of a :class:`ridgedyn.physics.viscoelastic.PronySeries` (None: elastic) over a step ``dt`` (s)."""
        if series is None:
            return cls(jnp.zeros((0, 0)), jnp.zeros((0,)), jnp.zeros((0, 0)), 1.0, 1.0)
        g, tau = np.asarray(series.g, float), np.asarray(series.tau, float)
        F = generator(g, tau)
        E = expm(F * dt)
        # int_0^dt E(t)^T D E(t) dt solves F^T Q + Q F = E^T D E - D (F is Hurwitz): robust for any dt,
        # where Van Loan's block exponential overflows once dt >> tau
        D = np.diag(1.0 / (g * tau))
        Qr = solve_continuous_lyapunov(F.T, E.T @ D @ E - D)
        gamma = (1.0 - np.sum(E @ g)) / series.g_inf
        return cls(jnp.asarray(E), jnp.asarray(g), jnp.asarray(0.5 * (Qr + Qr.T)), float(series.g_inf), float(gamma))

    @property
    def n_visc(self) -> int:
        return self.g.shape[0]

    def effective(self, f, k):
        """``f_E = (f - sum_i k_i) / g_inf`` (nL,) of the load ``f`` (nL,) and internal variables ``k`` (n, nL)."""
        return (f - jnp.sum(k, axis=0)) / self.g_inf

    def free(self, k0, f0):
        """``r0`` (nL,): the end effective load without the end force (``f_E1 = gamma f1 + r0``).

        Every map here is linear in its ``(k, f)`` arguments, so it also maps their ``G`` images."""
        if not self.n_visc:
            return jnp.zeros_like(f0)
        return -jnp.sum(self.E @ (k0 - self.g[:, None] * f0[None, :]), axis=0) / self.g_inf

    def advance(self, k0, f0, f1):
        """``k1 = E (k0 + g (f1 - f0))`` (n, nL)."""
        return self.E @ (k0 + self.g[:, None] * (f1 - f0)[None, :])

    def stored(self, fE, GfE, k, Gk):
        """``(elastic, arms)`` (J) stored in the residual: ``1/2 g_inf fE.G fE``, ``sum k_i.G k_i / (2 g_i)``.

        ``GfE`` (nL,) and ``Gk`` (n, nL) are the images under ``G`` of ``fE`` (nL,) and ``k`` (n, nL).
        """
        el = 0.5 * self.g_inf * jnp.dot(fE, GfE)
        if not self.n_visc:
            return el, jnp.zeros(())
        return el, 0.5 * jnp.sum(jnp.sum(k * Gk, axis=1) / self.g)

    def loss(self, k0, Gk0, f0, Gf0, f1, Gf1):
        """Viscous loss (J) of the residual's arms over the step from ``(k0, f0)`` to the held force ``f1``
        (each with its ``G`` image)."""
        if not self.n_visc:
            return jnp.zeros(())
        kp = k0 + self.g[:, None] * (f1 - f0)[None, :]
        Gkp = Gk0 + self.g[:, None] * (Gf1 - Gf0)[None, :]
        return jnp.sum(self.Qr * (kp @ Gkp.T))
