"""Say where each line of a spectrum comes from: the texture, the ridges, or a mode of the skin.

A sliding skin's spectrum has three kinds of lines. The texture's: a grating of period ``L`` scanned
at ``v`` puts lines at ``k v / L``, a random surface with wavelengths in ``[l_min, l_max]`` spreads
its power over ``[v / l_max, v / l_min]``. The ridges': ``n`` crests ``P`` apart sample the surface
at ``n`` points, so they add its response with the array factor ``|sum_j exp(2 pi i f j P / v)|^2``,
whose maxima sit at the ridge harmonics ``k v / P``. And the system's own: the modes of the skin on
its core with the contact held (:mod:`ridgedyn.physics.held_modes`), which ring wherever the drive
reaches them. :func:`explain_peaks` matches each of a spectrum's strongest peaks against such
:class:`LineSource` s, reports the share of the power in each line and, for ridged skin, the
ridge array's gain there (:func:`ridge_array_gain`: 1 on a ridge harmonic, 0 at a null). On a
random texture the ridge "lines" are no sharp lines but the array's lobes shaping the texture's band:
the gain tells how much of a peak's height the ridges' spacing accounts for.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridgedyn.analysis.spectra import band_power

__all__ = ["LineSource", "harmonic_sources", "band_source", "mode_sources", "texture_sources", "explain_peaks",
           "ridge_array_gain", "KINEMATIC_TOLERANCE", "MODE_TOLERANCE", "LINE_HALF_WIDTH_BINS", "FOLD_FLAG",
           "KEPT_POWER_FLAG"]

#: Half-width, as a fraction of the fundamental ``v / L``, within which a peak belongs to a kinematic
#: line ``k v / L`` (the convention of :func:`ridgedyn.analysis.spectra.analyze`'s ridge line).
KINEMATIC_TOLERANCE = 0.1
#: Relative half-width for a mode. A held-contact mode is a linearisation about the mean contact set: on
#: the main job's fingertip section the ramp's free ringing runs within 1.5 % of it, the driven core
#: bounce 1.3 % (mu = 0.01) to 3.3 % (mu = 0.4) above it (docs/theory/fingertip.md#held-contact-modes).
MODE_TOLERANCE = 0.05
#: A line's power is integrated over this many PSD bins on each side of its peak.
LINE_HALF_WIDTH_BINS = 1.5
#: A line at ``f`` is flagged as possibly folded when its record passes at least this fraction of the amplitude
#: of a component at ``fs - f``, the frequency above the Nyquist frequency that folds onto it (about -10 dB).
#: Instantaneous samples pass all of it. The interval means (:func:`ridgedyn.solvers.sampling.interval_mean_response`)
#: pass 0.63 just above the Nyquist frequency and 0.29 at 0.75 fs, so at 20 kHz they flag the lines above
#: about 5 kHz: the record alone cannot tell those from a fold (the whole fingertip's 9679 Hz friction line is its
#: 10 321 Hz stick-slip cycle, docs/theory/sampling.md).
FOLD_FLAG = 0.3
#: A line whose record keeps less than this fraction of its power (the interval means' passband: 0.998 at 500 Hz,
#: 0.97 at 2 kHz, 0.87 at 4 kHz at 20 kHz sampling) says so in the report.
KEPT_POWER_FLAG = 0.95


@dataclass(frozen=True)
class LineSource:
    """One candidate origin of spectral lines.

    Attributes
    ----------
    label : str
        e.g. ``"ridge 2 (2 v/P)"``.
    kind : str
        ``"texture"``, ``"ridge"`` or ``"mode"``.
    low, high : float
        Hz: a line (``low == high``) or a band.
    pad : float
        Hz added on each side when matching a peak (at least one PSD bin is always added).
    """

    label: str
    kind: str
    low: float
    high: float
    pad: float = 0.0

    def __post_init__(self):
        if not (0 <= self.low <= self.high and np.isfinite(self.high) and self.pad >= 0):
            raise ValueError(f"LineSource {self.label!r}: need 0 <= low <= high < inf and pad >= 0, got "
                             f"[{self.low}, {self.high}], pad {self.pad}")

    def matches(self, f: float, df: float) -> bool:
        """Whether a peak at ``f`` (Hz) of a PSD with bin width ``df`` (Hz) falls on this source."""
        pad = max(self.pad, df)
        return self.low - pad <= f <= self.high + pad


def harmonic_sources(kind: str, f0: float, fmax: float, name: str, symbol: str) -> list[LineSource]:
    """``k f0`` for ``k = 1, 2, ...`` up to ``fmax`` (Hz), labelled ``"{name} k (k {symbol})"``, each
    matched within :data:`KINEMATIC_TOLERANCE` ``f0``."""
    if not f0 > 0:
        return []
    n = int(np.floor(fmax / f0 * (1 + 1e-12)))
    return [LineSource(f"{name} {k} ({k} {symbol})" if k > 1 else f"{name} 1 ({symbol})", kind, k * f0, k * f0,
                       KINEMATIC_TOLERANCE * f0) for k in range(1, n + 1)]


def band_source(kind: str, low: float, high: float, label: str) -> LineSource:
    """A band ``[low, high]`` (Hz) of continuous content, e.g. a random texture's."""
    return LineSource(label, kind, low, high)


def mode_sources(freqs, name: str = "held-contact mode") -> list[LineSource]:
    """One source per mode frequency (Hz), labelled ``"{name} j (f Hz)"``, matched within
    :data:`MODE_TOLERANCE` of it; zero frequencies are left out."""
    return [LineSource(f"{name} {j} ({f:.0f} Hz)", "mode", float(f), float(f), MODE_TOLERANCE * float(f))
            for j, f in enumerate(np.asarray(freqs, float), 1) if f > 0]


def texture_sources(surface, velocity: float, fmax: float) -> list[LineSource]:
    """The lines (or band) a surface puts into a scan at ``velocity`` (m/s), up to ``fmax`` (Hz).

    ``surface`` is a :class:`ridgedyn.config.schema.SurfaceConfig`: ``sine`` gives the harmonics of
    ``v / wavelength``, ``random`` the band ``[v / lambda_max, v / lambda_min]``; a flat or measured
    (``file``) surface gives none (a measured profile's content is the profile's own).
    """
    if velocity <= 0:
        return []
    if surface.kind == "sine":
        return harmonic_sources("texture", velocity / surface.wavelength, fmax, "texture", "v/L")
    if surface.kind == "random":
        lo, hi = velocity / surface.lambda_max, velocity / surface.lambda_min
        return [band_source("texture", lo, hi, f"texture band ({lo:.0f}-{hi:.0f} Hz)")]
    return []


def ridge_array_gain(f, n_ridges: int, delay: float):
    """``|sum_{j<n} exp(2 pi i f j delay)|^2 / n^2`` at ``f`` (Hz): the ridge array's power gain.

    ``n_ridges`` crests a time ``delay = P / v`` (s) apart meet the same surface in turn, so their
    responses add with this factor (normalised to 1 at the ridge harmonics ``k / delay``).
    """
    x = np.pi * np.asarray(f, float) * delay
    s = np.sin(x)
    num = np.sin(n_ridges * x)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.where(np.abs(s) > 1e-12, (num / np.where(np.abs(s) > 1e-12, s, 1.0)) ** 2 / n_ridges ** 2, 1.0)
    return g


def explain_peaks(f: np.ndarray, P: np.ndarray, peaks: list[dict], sources: list[LineSource],
                  n: int = 8, ridges: tuple[int, float] | None = None, fold=None) -> list[dict]:
    """The ``n`` strongest of ``peaks``, each with the sources it falls on and its share of the power.

    Parameters
    ----------
    f, P : (nf,)
        One-sided PSD: frequencies (Hz, uniform) and density (unit^2/Hz).
    peaks : list of dict
        As :func:`ridgedyn.analysis.spectra.find_peaks` returns them (``frequency``, ``psd``, ...).
    sources : list of LineSource
    n : int
        How many peaks, strongest (highest PSD) first.
    ridges : (int, float), optional
        ``(n_ridges, P / v)`` of a ridged skin (s): each line then has ``ridge_array_gain``.
    fold : (float, callable), optional
        ``(fs, gain)`` of the record the PSD was taken from: its sample rate (Hz) and ``gain(f)``, the amplitude
        fraction it keeps of a component at ``f`` (Hz; 1 for instantaneous samples). Each line then has
        ``fold_from = fs - f`` (Hz) and ``fold_gain = gain(fs - f)``: a component there would show at ``f``;
        and ``kept_power = gain(f)^2``, the fraction of the line's own power the record keeps (its ``power``
        divided by this is the signal's).

    Returns
    -------
    list of dict
        ``frequency`` (Hz), ``psd``, ``power`` (unit^2, within ``LINE_HALF_WIDTH_BINS`` bins of the
        peak), ``share`` of the total power, ``sources`` (labels, the nearest first) and ``explained``
        (bool: at least one source), ``ridge_array_gain`` with ``ridges``, ``fold_from``, ``fold_gain`` and
        ``kept_power`` with ``fold``.
    """
    f = np.asarray(f, float)
    P = np.asarray(P, float)
    df = float(f[1] - f[0]) if f.size > 1 else 0.0
    total = band_power(f, P, float(f[0]), float(f[-1])) if f.size > 1 else 0.0
    hw = LINE_HALF_WIDTH_BINS * df
    out = []
    for pk in sorted(peaks, key=lambda p: -p["psd"])[:n]:
        fp = float(pk["frequency"])
        hits = [s for s in sources if s.matches(fp, df)]
        hits.sort(key=lambda s: 0.0 if s.low <= fp <= s.high else min(abs(fp - s.low), abs(fp - s.high)))
        power = band_power(f, P, max(fp - hw, float(f[0])), min(fp + hw, float(f[-1])))
        out.append({"frequency": fp, "psd": float(pk["psd"]), "power": power,
                    "share": power / total if total > 0 else float("nan"),
                    "sources": [s.label for s in hits], "explained": bool(hits)})
        if ridges is not None:
            out[-1]["ridge_array_gain"] = float(ridge_array_gain(fp, *ridges))
        if fold is not None:
            fs, gain = fold
            g_own, g_fold = np.asarray(gain(np.asarray([fp, fs - fp])), float)
            out[-1].update(fold_from=float(fs - fp), fold_gain=float(g_fold), kept_power=float(g_own ** 2))
    return out
