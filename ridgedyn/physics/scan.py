"""Scan and normal-loading protocols: surface position/velocity and indentation/force versus time.

The scan velocity is piecewise linear in time (knots ``t_k, v_k``), so the
surface position ``s(t)`` is its exact piecewise-quadratic integral. Profiles:

``constant``
    rest until ``start``, linear ramp to ``velocity`` over ``scan.ramp_time``, then constant.
``reverse``
    as constant, then a linear change from ``+velocity`` to ``-velocity`` over
    ``scan.ramp_time`` starting at ``reverse_time`` (the thesis's Figs. 18-20 in dynamics).
``vshape``
    to-and-fro: the speed rises linearly from 0 to ``velocity`` and back to 0 over
    each half period ``reverse_time``, alternating direction (the V-shaped speed
    profile of human exploration).

The scan starts after the normal load is applied (``start = loading.ramp_time``).
The normal load (indentation in displacement mode, force in force mode) follows
a smooth half-cosine ramp ``(1 - cos(pi t / ramp)) / 2`` to its target, so the
loading does not kick the skin.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ridgedyn.config import ConfigError, Config


class ScanProtocol(eqx.Module):
    """Piecewise-linear surface velocity and its exact integral.

    Attributes
    ----------
    t : array (k,)
        Knot times (s), increasing, ``t[0] = 0``.
    v : array (k,)
        Velocities at the knots (m/s); held constant after the last knot.
    s : array (k,)
        Positions at the knots (m), ``s[0] = 0``.
    """

    t: jnp.ndarray
    v: jnp.ndarray
    s: jnp.ndarray

    @classmethod
    def from_knots(cls, t, v) -> "ScanProtocol":
        t = np.asarray(t, float)
        v = np.asarray(v, float)
        if t.ndim != 1 or t.shape != v.shape or t[0] != 0 or np.any(np.diff(t) < 0):
            raise ValueError("knot times must start at 0 and not decrease, one velocity per knot")
        s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        return cls(jnp.asarray(t), jnp.asarray(v), jnp.asarray(s))

    def _seg(self, t):
        k = jnp.clip(jnp.searchsorted(self.t, t, side="right") - 1, 0, self.t.shape[0] - 1)
        tk, vk, sk = self.t[k], self.v[k], self.s[k]
        kn = jnp.minimum(k + 1, self.t.shape[0] - 1)
        span = self.t[kn] - tk
        a = jnp.where((kn > k) & (span > 0), (self.v[kn] - vk) / jnp.where(span > 0, span, 1.0), 0.0)
        return t - tk, vk, sk, a

    def velocity(self, t):
        """Surface velocity (m/s) at time(s) ``t`` (s); JAX-traceable."""
        tau, vk, _, a = self._seg(jnp.asarray(t))
        return vk + a * tau

    def position(self, t):
        """Surface displacement ``s(t)`` (m) at time(s) ``t`` (s); JAX-traceable."""
        tau, vk, sk, a = self._seg(jnp.asarray(t))
        return sk + vk * tau + 0.5 * a * tau**2


def make_scan(cfg: Config) -> ScanProtocol:
    """The scan protocol of ``cfg.scan`` over ``cfg.dynamic.duration``, starting after ``loading.ramp_time``."""
    sc = cfg.scan
    V, r, T = sc.velocity, sc.ramp_time, cfg.dynamic.duration
    t0 = cfg.loading.ramp_time
    if sc.profile == "constant":
        return ScanProtocol.from_knots([0.0, t0, t0 + r], [0.0, 0.0, V])
    if sc.profile == "reverse":
        tr = sc.reverse_time or (t0 + r + 0.5 * (T - t0 - r))
        if tr < t0 + r:
            raise ConfigError(f"scan.reverse_time must be 0 or in [{t0 + r:g}, inf) (after the load and velocity ramps), "
                              f"got {sc.reverse_time!r}")
        return ScanProtocol.from_knots([0.0, t0, t0 + r, tr, tr + r], [0.0, 0.0, V, V, -V])
    if sc.profile == "vshape":
        half = sc.reverse_time or 0.5 * (T - t0)
        if half <= 0:
            raise ConfigError(f"scan.reverse_time must be > 0 for profile 'vshape' when the load ramp fills the run, "
                              f"got {sc.reverse_time!r}")
        n_half = int(np.ceil(max(T - t0, half) / half)) + 1
        t, v = [0.0, t0], [0.0, 0.0]
        for k in range(n_half):
            sign = 1.0 if k % 2 == 0 else -1.0
            t += [t0 + (k + 0.5) * half, t0 + (k + 1) * half]
            v += [sign * V, 0.0]
        return ScanProtocol.from_knots(t, v)
    raise ConfigError(f"scan.profile must be one of constant, reverse, vshape, got {sc.profile!r}")  # pragma: no cover


def smooth_ramp(t, ramp_time: float):
    """Half-cosine ramp from 0 (t <= 0) to 1 (t >= ramp_time); a step at 0 when ``ramp_time = 0``."""
    t = jnp.asarray(t)
    if ramp_time <= 0:
        return jnp.where(t >= 0, 1.0, 0.0)
    x = jnp.clip(t / ramp_time, 0.0, 1.0)
    return 0.5 * (1 - jnp.cos(jnp.pi * x))


class LoadProtocol(eqx.Module):
    """Normal loading: indentation (m) in displacement mode, core force (N) in force mode.

    ``value(t) = target * smooth_ramp(t, ramp_time)``.
    """

    target: jnp.ndarray = eqx.field(converter=jnp.asarray)
    ramp_time: float = eqx.field(static=True)
    force: bool = eqx.field(static=True)

    def value(self, t):
        return self.target * smooth_ramp(t, self.ramp_time)


def make_load(cfg: Config) -> LoadProtocol:
    """Load protocol of ``cfg.loading`` (``mode``: displacement -> indentation, force -> normal_force)."""
    ld = cfg.loading
    if ld.mode == "force":
        return LoadProtocol(float(ld.normal_force), float(ld.ramp_time), True)
    return LoadProtocol(float(ld.indentation), float(ld.ramp_time), False)
