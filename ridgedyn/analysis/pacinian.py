"""Frequency sensitivity of the Pacinian (P) channel: a documented threshold curve and its weighting.

Model
-----
The detection threshold of the Pacinian channel, as a peak skin-displacement
amplitude d_T (m) of a sinusoid at frequency f (Hz), is modelled by the smooth
U-shaped curve

    d_T(f) = d_best * (x**-a + (a/b) * x**b) / (1 + a/b),     x = f / f_best,

whose minimum is exactly ``d_best`` at ``f_best`` (the derivative of the
bracket vanishes at x = 1). On log-log axes it falls with slope -a on the low
side (a = 2 is -12 dB/octave) and rises with slope +b on the high side. The
power weighting used by :func:`weight` and
:func:`ridgedyn.analysis.spectra.pacinian_weighted_power` is ``(d_best / d_T(f))**2``:
1 at the best frequency, the inverse of the threshold energy elsewhere
(the Bensmaia & Hollins 2005 idea that perceived fine roughness follows
Pacinian-weighted vibratory power).

Sources and what is verified
----------------------------
- U shape, response from about 60 Hz to 500-700 Hz, best frequency near
  200-300 Hz, afferent threshold about 10 nm at best frequency: Mountcastle et
  al. (1972); Bolanowski, Gescheider, Verrillo & Checkosky, JASA 84:1680
  (1988), as summarised in ``REFERENCES.md``. Per-frequency threshold values
  were *not* read from those papers: the curve is a fit to those summary
  facts, not to data.
- ``a = 2`` (-12 dB/octave below the best frequency) is the slope commonly
  quoted for the psychophysical P channel: **unverified** (recalled).
- ``b = 3`` is **our choice**: with a = 2 it puts the thresholds 20 dB above
  the best one at 61 Hz and 729 Hz, i.e. it reproduces "responds from
  60 Hz to 500-700 Hz" if "responds" means within 20 dB of the best
  threshold. That 20 dB reading is an assumption.
- The curve is for skin *displacement*. Applied to a pressure or force
  spectrum it is a relative weighting only: the transfer from the simulated
  proxy to displacement at the receptor is not modelled.

Uncertainty
-----------
:data:`UNCERTAINTY` gives the plausible range of every parameter;
:func:`weight_bounds` returns the pointwise min/max of the weighting over a
5 x 5 x 5 grid of that box (``d_best`` cancels from the weighting), so any
weighted power can be quoted with bounds.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PacinianCurve:
    """Parameters of the threshold curve (see module docstring).

    Attributes
    ----------
    f_best : float
        Best (most sensitive) frequency, Hz.
    d_best : float
        Threshold peak displacement at ``f_best``, m.
    slope_low : float
        ``a``: low-frequency log-log slope magnitude (2 = -12 dB/octave).
    slope_high : float
        ``b``: high-frequency log-log slope.
    """

    f_best: float = 250.0
    d_best: float = 10e-9
    slope_low: float = 2.0
    slope_high: float = 3.0

    def __post_init__(self):
        from ridgedyn.config import ConfigError

        for name in ("f_best", "d_best", "slope_low", "slope_high"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"PacinianCurve.{name} must be a finite number in (0, inf), got {v!r}")


#: The default curve (f_best 250 Hz, 10 nm, -12 dB/octave below, +18 dB/octave above).
DEFAULT = PacinianCurve()

#: Plausible range of each parameter (lo, hi); sources in the module docstring.
UNCERTAINTY = {
    "f_best": (200.0, 300.0),      # REFERENCES.md: best near 200-300 Hz
    "d_best": (3e-9, 30e-9),       # ~10 nm afferent; psychophysical values differ (unverified)
    "slope_low": (1.5, 2.5),       # -9 .. -15 dB/octave (unverified)
    "slope_high": (2.0, 4.0),      # our fit choice, see docstring
}


def threshold(f, curve: PacinianCurve = DEFAULT) -> np.ndarray:
    """Detection threshold (peak displacement, m) at frequencies ``f`` (Hz, any shape); inf at f <= 0."""
    f = np.asarray(f, dtype=float)
    a, b = curve.slope_low, curve.slope_high
    with np.errstate(divide="ignore", invalid="ignore"):
        x = f / curve.f_best
        d = curve.d_best * (x ** -a + (a / b) * x ** b) / (1.0 + a / b)
    return np.where(f > 0, d, np.inf)


def threshold_db(f, curve: PacinianCurve = DEFAULT) -> np.ndarray:
    """Threshold in dB re 1 um peak displacement (the psychophysics convention)."""
    return 20.0 * np.log10(threshold(f, curve) / 1e-6)


def weight(f, curve: PacinianCurve = DEFAULT) -> np.ndarray:
    """Dimensionless power weighting ``(d_best / d_T(f))**2``: 1 at ``f_best``, 0 at f <= 0."""
    return (curve.d_best / threshold(f, curve)) ** 2


def weight_bounds(f) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise (min, max) of :func:`weight` over a 5x5x5 grid of :data:`UNCERTAINTY` (``d_best`` cancels)."""
    ws = []
    grid = [np.linspace(*UNCERTAINTY[k], 5) for k in ("f_best", "slope_low", "slope_high")]
    for fb, a, b in itertools.product(*grid):
        ws.append(weight(f, PacinianCurve(f_best=fb, slope_low=a, slope_high=b)))
    ws = np.array(ws)
    return ws.min(axis=0), ws.max(axis=0)
