"""How a dynamic run records its signals: the mean over each sample interval, or the value at the sample time.

A run steps at ``dt`` and records every ``n_sub`` steps (``Ts = n_sub dt = 1 / dynamic.sample_rate``). A value
taken at the sample times holds whatever the skin does above the Nyquist frequency ``1 / (2 Ts)`` folded back
below it: a stick-slip oscillation's harmonics reach the modal cutoff and beyond, and on the ``dynamic`` preset
(flat surface, stick-slip at 3.27 kHz, sampled at 20 kHz) the sixth, at 19.6 kHz, lands at 390 Hz, in the
Pacinian band. There the instantaneous record's 60-500 Hz power of the normal force came out 5.1x the value
of the record taken at every step (the explicit solver: 6.9x), of the friction force 1.5x, of the base pressure
1.04x; the interval means were within 1 % (docs/theory/sampling.md).

``dynamic.sampling = "mean"`` (the default) records the :data:`SIGNALS` as their mean over the interval that
starts at the sample's time, ``[t_k, t_k + Ts]``: the trapezoidal rule over its ``n_sub`` steps (half the values at
the two ends, the others whole), centred on ``t_k + Ts / 2`` whatever the step (:func:`interval_mean_offset`), so
that two solvers on different steps record the same continuous-time mean to ``O(dt^2)``. It is the
integrate-and-dump filter of a data-acquisition front end, with the response :func:`interval_mean_response`
(``sinc(f Ts)`` as ``dt -> 0``): nulls on the sample rate's multiples, and a component ``k fs +- f`` that would
fold onto ``f`` attenuated by about ``f / (k fs)``: at most 1 / 40 in amplitude, 1 / 1600 in power, for the band
below 500 Hz at 20 kHz. It passes 0.999 of the amplitude at 500 Hz and 0.955 at 3.27 kHz (6.25 us steps).

Each sampler says what it integrates (``integrand``) and how that becomes the signals (``signals_of``): the
explicit solver integrates the signals themselves (gathers from vectors its step keeps), the modal solver the
state's fields that the signals read linearly, so that its row products run once a sample (1.4 % more time a
step on the default mesh). The state, the energies, the contact fields and the other outputs are
instantaneous values at the sample time. ``"instant"`` records every output at the sample time.
"""
from __future__ import annotations

import numpy as np

__all__ = ["SIGNALS", "interval_mean_response", "interval_mean_offset"]

#: the scalar and probe signals a run records as interval means under ``dynamic.sampling = "mean"``: the
#: sensor-like time series the spectral tools read
SIGNALS = ("pressure", "base_sensor_pressure", "normal_force", "friction_force", "core_position",
           "probe_sxx", "probe_syy", "probe_sxy")


def interval_mean_response(f, dt: float, n_sub: int):
    """Complex response ``H(f)`` of the interval mean: the trapezoidal rule over the values at ``t + j dt``,
    ``j = 0..n_sub``.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    dt : float
        The time step (s).
    n_sub : int
        Steps per sample.

    Returns
    -------
    ndarray, complex, the shape of ``f``
        ``(1/N) (1/2 + sum_{j=1}^{N-1} exp(2 pi i f j dt) + exp(2 pi i f N dt) / 2)``: the recorded amplitude and
        phase of ``exp(2 pi i f t)`` relative to its value at the sample time ``t``. Its modulus is
        ``|cos(pi f dt) sin(pi f N dt) / (N sin(pi f dt))|``: 1 at ``f = 0``, 0 on the multiples of the sample rate
        ``1 / (N dt)`` below the step rate, ``|sinc(f N dt)|`` as ``dt -> 0``; its phase ``pi f N dt``.
    """
    f = np.asarray(f, float)
    w = np.ones(n_sub + 1)
    w[[0, -1]] = 0.5
    j = np.arange(n_sub + 1)
    return (w * np.exp(2j * np.pi * f[..., None] * j * dt)).sum(axis=-1) / n_sub


def interval_mean_offset(dt: float, n_sub: int) -> float:
    """How far (s) after its sample time an interval mean is centred: ``n_sub dt / 2``, half the sample period
    (its phase is :func:`interval_mean_response`'s)."""
    return 0.5 * n_sub * dt
