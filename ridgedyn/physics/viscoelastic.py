"""Generalized Maxwell (Prony series) skin: relaxation, exact step recursion, stored energy, dissipation.

Convention
----------
The relaxation modulus is normalised by the *instantaneous* (glassy) modulus,
as in the quasi-linear viscoelastic fingerpad model of Pawluk & Howe (1999):

    E(t) = E_0 g(t),   g(t) = g_inf + sum_i g_i exp(-t / tau_i),   g(0) = 1,

so ``material.youngs_modulus`` is ``E_0`` (the stiffness an impact or a kHz
vibration sees), ``g_inf = 1 - sum_i g_i`` is the relaxed (long-term) fraction
and ``E_inf = g_inf E_0``. Poisson's ratio is the same for every term, so the
whole tensor relaxes with ``g(t)`` and the relaxation acts on the assembled
stiffness ``K = K(E_0)``.

Internal variables
------------------
One displacement-like field ``h_i`` (ndof,) per term (the spring extension of
Maxwell arm ``i`` times ``g_i``; arm spring ``g_i K``, dashpot time ``tau_i``):

    h_i' + h_i / tau_i = g_i u',
    f_int = K (g_inf u + sum_i h_i)          (internal force, N).

A step strain ``u_0`` gives ``h_i(t) = g_i u_0 exp(-t / tau_i)``, so
``f_int = K u_0 g(t)``: the Prony relaxation exactly.

Exact recursion over a step of length ``dt`` with ``u`` linear in time (the
central-difference displacement is piecewise linear: ``u_{n+1} - u_n = dt v_{n+1/2}``):

    h_i^{n+1} = a_i h_i^n + b_i (u_{n+1} - u_n),
    a_i = exp(-x_i),  b_i = g_i (1 - a_i) / x_i,  x_i = dt / tau_i.

The explicit solver carries ``h_i`` and ``H_i = K h_i``; ``H_i`` follows the same
recursion with ``K u_{n+1} - K u_n = dt K v_{n+1/2}``, which the step computes
anyway, so the step keeps one K-product.

Energy
------
Stored in arm ``i``: ``psi_i = h_i . K h_i / (2 g_i)``; dissipated at the rate
``h_i . K h_i / (g_i tau_i)``. Over a step with ``u`` linear the dissipated energy
is integrated in closed form (:func:`step_dissipation_coefficients`), independently
of the work the body does on the arms, so the energy balance that books it is a
check, not an identity.

Calibration (defaults)
----------------------
Time constants 4 ms, 70 ms, 1.4 s: Pawluk & Howe, J Biomech Eng 121:178 (1999),
reduced relaxation function of the fingerpad in compression. The magnitudes of
that paper were not available here; the defaults ``g = (0.665, 0.192, 0.109)``,
``g_inf = 0.033`` are the least-squares fit (:func:`calibrate_magnitudes`) of the
hysteretic loss of a triangular load-unload cycle to the 80 % that Wang & Hayward,
J Biomech 40:851 (2007) measured "for a wide range of loading conditions", over
loading times 20 ms - 1 s; the fit stays within 77-82 % from 10 ms to 1 s (and rises
to 100 % at 3 s, where the stress reverses on unloading). The
tapping study's 81 % dissipation (Jindrich et al. 2003) is consistent with it.
See ``docs/theory/fingertip.md`` for the uncertainty.
"""
from __future__ import annotations

from dataclasses import dataclass

import equinox as eqx
import jax.numpy as jnp
import numpy as np

#: Pawluk & Howe (1999) time constants (s)
PAWLUK_HOWE_TAU = (4e-3, 70e-3, 1.4)
#: hysteretic loss of fingerpad skin (Wang & Hayward 2007)
WANG_HAYWARD_LOSS = 0.80


@dataclass(frozen=True)
class PronySeries:
    """Normalised relaxation function ``g(t) = g_inf + sum g_i exp(-t / tau_i)``.

    Attributes
    ----------
    g : ndarray (n,)
        Term magnitudes (fractions of the instantaneous modulus), each > 0, sum < 1.
    tau : ndarray (n,)
        Time constants (s), > 0.
    """

    g: np.ndarray
    tau: np.ndarray

    def __post_init__(self):
        g = np.atleast_1d(np.asarray(self.g, float))
        tau = np.atleast_1d(np.asarray(self.tau, float))
        if g.shape != tau.shape or np.any(g <= 0) or np.any(tau <= 0) or g.sum() >= 1:
            raise ValueError(f"need g_i > 0, sum g_i < 1, tau_i > 0 of equal length; got g={g}, tau={tau}")
        object.__setattr__(self, "g", g)
        object.__setattr__(self, "tau", tau)

    @property
    def g_inf(self) -> float:
        """Relaxed (long-term) fraction of the instantaneous modulus."""
        return float(1.0 - self.g.sum())

    def relaxation(self, t):
        """``g(t)`` for times ``t`` (s), any shape."""
        t = np.asarray(t, float)
        return self.g_inf + np.sum(self.g * np.exp(-t[..., None] / self.tau), axis=-1)

    def complex_modulus(self, omega):
        """``(E'/E_0, E''/E_0)`` at angular frequencies ``omega`` (rad/s): storage and loss moduli.

        ``E*(w)/E_0 = g_inf + sum g_i (i w tau_i) / (1 + i w tau_i)``.
        """
        wt = np.asarray(omega, float)[..., None] * self.tau
        storage = self.g_inf + np.sum(self.g * wt * wt / (1 + wt * wt), axis=-1)
        loss = np.sum(self.g * wt / (1 + wt * wt), axis=-1)
        return storage, loss

    def loss_factor(self, omega):
        """``tan delta = E''/E'`` (a mode at ``omega`` has damping ratio about half of it)."""
        s, l = self.complex_modulus(omega)
        return l / s

    def step_coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``(a, b)`` (n,) of the exact recursion ``h+ = a h + b (u+ - u)`` over a step ``dt`` (s)."""
        x = dt / self.tau
        a = np.exp(-x)
        return a, self.g * (-np.expm1(-x)) / x

    def step_dissipation_coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(c_hh, c_hd, c_dd)`` (n,): energy dissipated by arm ``i`` over a step with ``u`` linear,

        ``D_i = c_hh h.K h + c_hd h.K d + c_dd d.K d``, with ``h = h_i^n`` and ``d = u_{n+1} - u_n``
        (J when ``K`` is in N/m). Exact integral of ``h(s).K h(s) / (g tau)`` over the step.
        """
        g, tau = self.g, self.tau
        x = dt / tau
        om = -np.expm1(-x)                       # 1 - a
        c_hh = (1 - np.exp(-2 * x)) / (2 * g)
        c_hd = om * om / x                       # 2 (g tau / dt) tau (1 - a)^2 / 2 / (g tau)
        # integral_0^x (1 - e^-y)^2 dy, by its Taylor series where the closed form cancels
        series = x ** 3 / 3 - x ** 4 / 4 + 7 * x ** 5 / 60 - x ** 6 / 24 + 31 * x ** 7 / 2520
        closed = x + np.expm1(-x) * (3 - np.exp(-x)) / 2
        q = np.where(x < 0.02, series, closed)
        c_dd = g * q / (x * x)
        return c_hh, c_hd, c_dd

    def triangle_cycle_loss(self, t_load: float, n: int = 4000) -> float:
        """Hysteretic loss ``(W_in - W_out) / W_in`` of a strain ramped up over ``t_load`` (s) and back.

        Computed with the exact recursion on ``2 n`` steps (the strain is piecewise linear, so it is
        exact up to the trapezoidal work quadrature).
        """
        t = np.linspace(0.0, 2 * t_load, 2 * n + 1)
        e = np.where(t <= t_load, t / t_load, 2 - t / t_load)
        a, b = self.step_coefficients(t[1] - t[0])
        h = np.zeros_like(self.g)
        s = np.empty_like(t)
        s[0] = 0.0
        for k in range(1, t.size):
            h = a * h + b * (e[k] - e[k - 1])
            s[k] = self.g_inf * e[k] + h.sum()
        w = 0.5 * (s[1:] + s[:-1]) * np.diff(e)
        w_in, w_out = w[:n].sum(), -w[n:].sum()
        return float((w_in - w_out) / w_in)


def calibrate_magnitudes(tau=PAWLUK_HOWE_TAU, loss: float = WANG_HAYWARD_LOSS,
                         t_load=tuple(np.logspace(np.log10(0.02), 0.0, 7))) -> PronySeries:
    """Magnitudes ``g_i`` for fixed ``tau_i`` whose triangle-cycle loss is ``loss`` over the loading times ``t_load``.

    Least squares over ``t_load`` (s); the fingerpad's loss was measured as roughly rate-independent
    (Wang & Hayward 2007), which a linear Prony series can only approximate over a finite range.
    """
    from scipy.optimize import least_squares

    tau = np.asarray(tau, float)

    def mags(w):  # g_i = w_i / (1 + sum w): every g_i > 0 and g_inf > 0 by construction
        return w / (1 + w.sum())

    def res(w):
        return [PronySeries(mags(w), tau).triangle_cycle_loss(T, n=1000) - loss for T in t_load]

    r = least_squares(res, np.full(tau.size, 1.0), bounds=(1e-9, np.inf), xtol=1e-12)
    return PronySeries(mags(r.x), tau)


def from_material(material) -> PronySeries | None:
    """The :class:`PronySeries` of a ``material`` config section, or None for ``model = 'elastic'``."""
    if material.model == "elastic":
        return None
    g = np.array([material.prony_g1, material.prony_g2, material.prony_g3])
    tau = np.array([material.prony_tau1, material.prony_tau2, material.prony_tau3])
    keep = g > 0
    return PronySeries(g[keep], tau[keep])


def _jax_step_coefficients(g, tau, dt):
    """JAX version of :meth:`PronySeries.step_coefficients` and :meth:`PronySeries.step_dissipation_coefficients`."""
    x = dt / tau
    a = jnp.exp(-x)
    om = -jnp.expm1(-x)
    b = g * om / x
    c_hh = (1 - jnp.exp(-2 * x)) / (2 * g)
    c_hd = om * om / x
    series = x ** 3 / 3 - x ** 4 / 4 + 7 * x ** 5 / 60 - x ** 6 / 24 + 31 * x ** 7 / 2520
    closed = x + jnp.expm1(-x) * (3 - a) / 2
    c_dd = g * jnp.where(x < 0.02, series, closed) / (x * x)
    return a, b, c_hh, c_hd, c_dd


class ViscoelasticOperator(eqx.Module):
    """The Prony terms as the explicit solver uses them (JAX leaves; the coefficients follow ``dt``).

    Attributes
    ----------
    g, tau : (n,)
        Magnitudes and time constants (s).
    g_inf : float
        ``1 - sum g``.
    """

    g: jnp.ndarray
    tau: jnp.ndarray
    g_inf: jnp.ndarray

    def coefficients(self, dt):
        """``(a, b, c_hh, c_hd, c_dd)``, each (n,), for a step ``dt`` (s): see :class:`PronySeries`."""
        return _jax_step_coefficients(self.g, self.tau, dt)


def operator(series: PronySeries) -> ViscoelasticOperator:
    """The JAX :class:`ViscoelasticOperator` of ``series``."""
    return ViscoelasticOperator(jnp.asarray(series.g), jnp.asarray(series.tau), jnp.asarray(series.g_inf))


@dataclass(frozen=True)
class ModalPronyMaps:
    """Exact one-step maps of mass-normalised modes of a Prony skin (for a reduced-order solver).

    For ``K``-proportional relaxation the modes of ``(K, M)`` stay uncoupled, and each mode ``k``
    (angular frequency ``w`` of the instantaneous stiffness) carries ``n`` modal internal variables
    ``h_i`` (the projections of the per-DOF ``h_i``):

        q' = v,
        v' = -w^2 (g_inf q + sum_i h_i) - c v + g(t),
        h_i' = g_i v - h_i / tau_i,

    with ``c = 2 zeta w`` any extra (Rayleigh) damping and ``g(t)`` the modal force, linear over the
    step (``"linear"`` hold) or held at its end value (``"constant"``). With the augmented state
    ``z = (q, v, h_1..h_n, g, g')`` and its constant generator, ``z(h) = exp(F h) z(0)`` exactly.

    Attributes
    ----------
    A : (m, 2+n, 2+n)
        Transition of ``x = (q, v, h_1..h_n)`` over the step.
    B0, B1 : (m, 2+n)
        Response to the start and end force (``x1 = A x0 + B0 g0 + B1 g1``).
    Qd, Qv, Qw : (m, 4+n, 4+n)
        Gramians of the Rayleigh loss, the viscous loss and the force work over the step,
        quadratic forms of ``z0 = (q, v, h, g0, (g1 - g0) / h)`` (linear hold) or ``(q, v, h, g1, 0)``.
    """

    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    Qd: np.ndarray
    Qv: np.ndarray
    Qw: np.ndarray

    @staticmethod
    def stored_energy(series: PronySeries, omega, q, v, h):
        """Kinetic plus stored energy (J) of modes ``(q, v)`` (m,) with internal variables ``h`` (m, n)."""
        w2 = np.asarray(omega) ** 2
        return 0.5 * v * v + 0.5 * w2 * series.g_inf * q * q + 0.5 * w2 * np.sum(h * h / series.g, axis=-1)


def modal_prony_maps(series: PronySeries, omega, c, h: float, hold: str = "linear") -> ModalPronyMaps:
    """:class:`ModalPronyMaps` for modes ``omega`` (m,) (rad/s, instantaneous modulus), damping ``c`` (m,) (1/s), step ``h`` (s)."""
    from scipy.linalg import expm

    if hold not in ("linear", "constant"):
        raise ValueError(f"hold must be 'linear' or 'constant', got {hold!r}")
    omega = np.atleast_1d(np.asarray(omega, float))
    c = np.broadcast_to(np.asarray(c, float), omega.shape)
    n = series.g.size
    nx, nz = 2 + n, 4 + n
    m = omega.size
    A = np.zeros((m, nx, nx))
    B0 = np.zeros((m, nx))
    B1 = np.zeros((m, nx))
    Qd, Qv, Qw = (np.zeros((m, nz, nz)) for _ in range(3))
    ig, igp = 2 + n, 3 + n                      # positions of g and g' in z

    def van_loan(F, Q):
        C = np.zeros((2 * nz, 2 * nz))
        C[:nz, :nz] = -F.T
        C[:nz, nz:] = Q
        C[nz:, nz:] = F
        E = expm(C * h)
        G = E[nz:, nz:].T @ E[:nz, nz:]
        return 0.5 * (G + G.T)

    for k in range(m):
        w2 = omega[k] ** 2
        F = np.zeros((nz, nz))
        F[0, 1] = 1.0
        F[1, 0], F[1, 1], F[1, 2:2 + n], F[1, ig] = -w2 * series.g_inf, -c[k], -w2, 1.0
        F[2:2 + n, 1] = series.g
        F[2:2 + n, 2:2 + n] = np.diag(-1.0 / series.tau)
        F[ig, igp] = 1.0
        E = expm(F * h)
        A[k] = E[:nx, :nx]
        if hold == "linear":
            B0[k] = E[:nx, ig] - E[:nx, igp] / h
            B1[k] = E[:nx, igp] / h
        else:
            B1[k] = E[:nx, ig]
        qd = np.zeros((nz, nz))
        qd[1, 1] = c[k]
        qv = np.zeros((nz, nz))
        qv[2:2 + n, 2:2 + n] = np.diag(w2 / (series.g * series.tau))
        qw = np.zeros((nz, nz))
        qw[1, ig] = qw[ig, 1] = 0.5
        Qd[k], Qv[k], Qw[k] = van_loan(F, qd), van_loan(F, qv), van_loan(F, qw)
    return ModalPronyMaps(A, B0, B1, Qd, Qv, Qw)
