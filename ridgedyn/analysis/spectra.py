"""Vibration spectra of a sampled signal: Welch PSD, spectrogram, peaks and harmonics, band powers.

Conventions
-----------
- A signal ``x`` (n,) in unit U sampled at ``fs`` Hz has a one-sided power
  spectral density ``P`` in U^2/Hz (Pa^2/Hz for the pressure proxy, N^2/Hz for
  forces) on frequencies ``f`` = k * df, df = fs / nperseg (``scipy.signal.welch``,
  ``scaling="density"``, each segment's mean removed).
- Powers are integrals of ``P`` over frequency, in U^2 (Pa^2). Each PSD value
  stands for the cell [f_k - df/2, f_k + df/2]; a band [lo, hi] collects the
  overlap of every cell with it (fractional edge cells), and a band reaching
  0 or Nyquist collects the whole end cell, so that ``band_power(0, fs/2)`` is
  ``total_power`` = sum(P) df, the window-weighted mean square of the signal
  about its segment means (Parseval).
- All FFTs run on the engine chosen by :func:`ridgedyn.analysis.fft.fft_engine`.

Mechanoreceptor bands (:data:`BANDS`) carry their source; the Pacinian
weighting is :mod:`ridgedyn.analysis.pacinian`.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import scipy.signal

from ridgedyn.analysis import pacinian
from ridgedyn.config import ConfigError
from ridgedyn.analysis.fft import fft_engine

#: Mechanoreceptor channels: name -> (low Hz, high Hz, source). Only the Pacinian
#: band is from the issue / REFERENCES.md; the others are textbook ranges, unverified.
BANDS: dict[str, tuple[float, float, str]] = {
    "pacinian": (60.0, 500.0, "PC / RA-II: ~60 to 500-700 Hz, Mountcastle 1972, Bolanowski et al. 1988 (REFERENCES.md)"),
    "meissner": (5.0, 50.0, "RA-I (flutter, NP I channel): ~5-50 Hz, textbook range (Johnson 2001), unverified"),
    "merkel": (0.4, 5.0, "SA-I (NP III channel): below ~5 Hz, textbook range, unverified"),
    "ruffini": (100.0, 500.0, "SA-II (NP II channel): ~100-500 Hz per Bolanowski 1988 four-channel model, unverified"),
}

WINDOWS = ("hann", "hamming", "blackman", "boxcar")


class BandResolutionWarning(UserWarning):
    """The band of interest is narrower than two cells of the spectrum, or starts inside its first cell."""


def band_resolved(lo: float, hi: float, df: float) -> bool:
    """Whether a spectrum of resolution ``df`` (Hz) resolves the band [``lo``, ``hi``] (Hz).

    It needs two cells across the band, and a low edge of 0 or at least one cell above 0: the first
    cell holds the leakage of each segment's trend, which a band starting inside it collects.
    """
    return (hi - lo) >= 2 * df * (1 - 1e-12) and (lo == 0 or lo >= df * (1 - 1e-12))


def check_band(band_low: float, band_high: float, fs: float, what: str = "spectrum.band") -> None:
    """Raise :class:`ConfigError` unless ``0 <= band_low < band_high <= fs/2``."""
    nyq = fs / 2.0
    if not (0.0 <= band_low < band_high):
        raise ConfigError(f"{what}_low must be in [0, {what}_high={band_high:g}) Hz, got {band_low!r}")
    if band_high > nyq * (1 + 1e-12):
        raise ConfigError(f"{what}_high must be in ({band_low:g}, {nyq:g}] Hz (the Nyquist frequency of a "
                          f"signal sampled at {fs:g} Hz), got {band_high!r}")


def welch_segment(n: int, fs: float, segment_duration: float = 0.0, band_low: float = 60.0) -> int:
    """Welch segment length (samples) for a record of ``n`` samples.

    ``segment_duration > 0`` gives ``round(segment_duration * fs)``. The automatic
    choice (0) aims at ~8 half-overlapping segments (2n/9 samples) but never
    resolves worse than df = band_low / 4 (a segment of at least 4/band_low
    seconds), and never exceeds the record: short runs get fewer, longer
    segments (down to one periodogram), i.e. resolution before variance.
    """
    if n < 8:
        from ridgedyn.errors import UsageError

        raise UsageError(f"the signal has {n} samples; a spectrum needs at least 8")
    if segment_duration > 0:
        nper = int(round(segment_duration * fs))
    else:
        nper = int(2 * n // 9)
        if band_low > 0:
            nper = max(nper, int(math.ceil(4.0 * fs / band_low)))
    return int(min(max(nper, 8), n))


def psd(signal, fs: float, *, window: str = "hann", segment_duration: float = 0.0, overlap: float = 0.5,
        band_low: float = 60.0, engine: str = "pyfftw", threads: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch power spectral density.

    Parameters
    ----------
    signal : array_like, shape (n,)
        Samples in unit U.
    fs : float
        Sample rate, Hz.
    window, segment_duration, overlap
        Welch window name, segment length in s (0 = auto, :func:`welch_segment`)
        and overlap fraction in [0, 1).
    band_low : float
        Lowest frequency of interest (Hz); sets the automatic segment length.
    engine, threads
        FFT engine (:func:`ridgedyn.analysis.fft.fft_engine`).

    Returns
    -------
    f : ndarray, shape (nperseg//2 + 1,)
        Frequencies, Hz.
    Pxx : ndarray, same shape
        PSD, U^2/Hz.
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ConfigError(f"signal must be one-dimensional (n,), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        from ridgedyn.errors import UsageError

        raise UsageError("the signal contains NaN or infinite values")
    if window not in WINDOWS:
        raise ConfigError(f"spectrum.window must be one of {', '.join(WINDOWS)}, got {window!r}")
    if not 0.0 <= overlap < 1.0:
        raise ConfigError(f"spectrum.overlap must be in [0, 1), got {overlap!r}")
    nper = welch_segment(x.size, fs, segment_duration, band_low)
    nover = min(int(round(overlap * nper)), nper - 1)
    with fft_engine(engine, threads):
        f, p = scipy.signal.welch(x, fs=fs, window=window, nperseg=nper, noverlap=nover,
                                  detrend="constant", scaling="density", return_onesided=True)
    return f, p


def spectrogram(signal, fs: float, *, window: str = "hann", segment_duration: float = 0.0, overlap: float = 0.75,
                engine: str = "pyfftw", threads: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Short-time PSD.

    Returns ``f`` (nf,) Hz, ``t`` (nt,) s (segment centres from the first sample)
    and ``S`` (nf, nt) in U^2/Hz. The automatic segment (0) is about n/16
    samples, at least 16.
    """
    x = np.asarray(signal, dtype=float)
    n = x.size
    if n < 16:
        from ridgedyn.errors import UsageError

        raise UsageError(f"the signal has {n} samples; a spectrogram needs at least 16")
    nper = int(round(segment_duration * fs)) if segment_duration > 0 else max(16, n // 16)
    nper = min(nper, n)
    nover = min(int(round(overlap * nper)), nper - 1)
    with fft_engine(engine, threads):
        f, t, s = scipy.signal.spectrogram(x, fs=fs, window=window, nperseg=nper, noverlap=nover,
                                           detrend="constant", scaling="density", mode="psd")
    return f, t, s


def _cell_weights(f: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Fraction of each PSD cell [f_k - df/2, f_k + df/2] inside [lo, hi] (end cells open at 0 / Nyquist)."""
    f = np.asarray(f, dtype=float)
    if f.size < 2:
        return np.ones_like(f)
    df = f[1] - f[0]
    lo_eff = -np.inf if lo <= f[0] else lo
    hi_eff = np.inf if hi >= f[-1] else hi
    a = np.maximum(f - df / 2, lo_eff)
    b = np.minimum(f + df / 2, hi_eff)
    return np.clip((b - a) / df, 0.0, 1.0)


def band_power(f, P, lo: float, hi: float) -> float:
    """Integral of the PSD over [lo, hi] Hz (U^2; Pa^2 for pressure), edge cells counted fractionally.

    Raises
    ------
    ConfigError
        ``lo >= hi``, ``lo < 0``, or ``hi`` above the top of the spectrum's last cell, ``f[-1] + df / 2`` (the
        Nyquist frequency of its samples for an odd segment, half a cell above it for an even one): the power
        there was never recorded, and counting it as zero gave a band of 600-900 Hz of a 1 kHz record a
        power of 0, and 60-500 Hz of an 800 Hz one the power of 60-400 Hz.
    """
    f = np.asarray(f, dtype=float)
    P = np.asarray(P, dtype=float)
    if not lo < hi:
        raise ConfigError(f"band low edge must be below its high edge, got [{lo!r}, {hi!r}]")
    if lo < 0:
        raise ConfigError(f"band low edge must be in [0, {hi!r}) Hz, got {lo!r}")
    top = f[-1] + 0.5 * (f[1] - f[0]) if f.size > 1 else np.inf
    if hi > top * (1 + 1e-12):
        raise ConfigError(f"band high edge must be in ({lo!r}, {top:.6g}] Hz (the top of the spectrum's last cell: "
                          f"the Nyquist frequency of its samples), got {hi!r}")
    df = f[1] - f[0] if f.size > 1 else 1.0
    return float(np.sum(P * _cell_weights(f, lo, hi)) * df)


def total_power(f, P) -> float:
    """Integral of the PSD over all frequencies (U^2)."""
    f = np.asarray(f, dtype=float)
    df = f[1] - f[0] if f.size > 1 else 1.0
    return float(np.sum(P) * df)


def spectral_centroid(f, P, band: tuple[float, float] | None = None) -> float:
    """Power-weighted mean frequency sum(f P w) / sum(P w) (Hz) over ``band`` (default: all); NaN if no power."""
    f = np.asarray(f, dtype=float)
    P = np.asarray(P, dtype=float)
    w = np.ones_like(f) if band is None else _cell_weights(f, *band)
    den = np.sum(P * w)
    return float(np.sum(f * P * w) / den) if den > 0 else float("nan")


def pacinian_weighted_power(f, P, curve: pacinian.PacinianCurve = pacinian.DEFAULT) -> float:
    """Integral of ``P(f) * pacinian.weight(f)`` (U^2): power as the Pacinian channel weighs it."""
    f = np.asarray(f, dtype=float)
    df = f[1] - f[0] if f.size > 1 else 1.0
    return float(np.sum(np.asarray(P) * pacinian.weight(f, curve)) * df)


def _refine(f, logp, k) -> tuple[float, float]:
    """Parabolic interpolation of a log-PSD maximum at bin k: (frequency, log value)."""
    if 0 < k < len(f) - 1:
        a, b, c = logp[k - 1], logp[k], logp[k + 1]
        den = a - 2 * b + c
        if den < 0:
            d = 0.5 * (a - c) / den
            d = float(np.clip(d, -0.5, 0.5))
            return float(f[k] + d * (f[1] - f[0])), float(b - 0.25 * (a - c) * d)
    return float(f[k]), float(logp[k])


def find_peaks(f, P, n: int = 8, prominence_db: float = 6.0, fmin: float = 0.0, range_db: float = 40.0) -> list[dict]:
    """Spectral lines: local maxima of 10 log10 P standing ``prominence_db`` above their surroundings.

    Maxima more than ``range_db`` below the highest PSD value above ``fmin`` are
    ignored (they are mostly estimator noise of a Welch PSD with few averages).

    Returns up to ``n`` dicts sorted by decreasing PSD, each with ``frequency``
    (Hz, parabolic-interpolated on the log PSD), ``psd`` (U^2/Hz),
    ``prominence_db`` and ``bin``. Maxima below ``fmin`` Hz are ignored.
    """
    f = np.asarray(f, dtype=float)
    P = np.asarray(P, dtype=float)
    floor = max(np.max(P) * 1e-30, np.finfo(float).tiny)   # a normal number: a zero PSD (a node that never touches)
    logp = 10 * np.log10(np.maximum(P, floor))
    idx, props = scipy.signal.find_peaks(logp, prominence=prominence_db)
    top = np.max(logp[f >= fmin]) if np.any(f >= fmin) else np.max(logp)
    keep = (f[idx] >= fmin) & (logp[idx] >= top - range_db)
    idx, prom = idx[keep], props["prominences"][keep]
    order = np.argsort(-P[idx])[:n]
    out = []
    for k, pr in zip(idx[order], prom[order]):
        fr, lp = _refine(f, logp, int(k))
        out.append({"frequency": fr, "psd": float(10 ** (lp / 10)), "prominence_db": float(pr), "bin": int(k)})
    return out


def harmonics(f, P, f0: float, n_max: int = 10, rel_tol: float = 0.03) -> list[dict]:
    """Look for lines at integer multiples of ``f0`` (Hz).

    For each order k = 1.. with k f0 below Nyquist (at most ``n_max``), the
    window k f0 +- max(2.5 df, rel_tol k f0) is searched (2.5 df holds the main lobe of a Hann-windowed line). Each entry has
    ``order``, ``expected`` (Hz), ``frequency`` (of the window's maximum, parabolic-interpolated on the log PSD, Hz),
    ``psd`` (U^2/Hz), ``power`` (U^2, integral over the window) and
    ``contrast`` (window maximum over the median PSD of the surrounding
    +- 5 windows; ~1 means no line) and ``is_peak`` (the maximum is a local
    maximum of the whole PSD, not the rising flank of something outside the window).
    """
    f = np.asarray(f, dtype=float)
    P = np.asarray(P, dtype=float)
    df = f[1] - f[0]
    out = []
    for k in range(1, n_max + 1):
        fk = k * f0
        if fk > f[-1]:
            break
        hw = max(2.5 * df, rel_tol * fk)
        sel = np.flatnonzero((np.abs(f - fk) <= hw) & (f > 0))  # never the DC bin
        if sel.size == 0:
            continue
        j = int(sel[np.argmax(P[sel])])
        fj, _ = _refine(f, 10 * np.log10(np.maximum(P, np.max(P) * 1e-30 + 1e-300)), j)
        around = (np.abs(f - fk) <= 5 * hw) & ~(np.abs(f - fk) <= hw) & (f > 0)
        bg = float(np.median(P[around])) if np.any(around) else float("nan")
        out.append({"order": k, "expected": fk, "frequency": fj, "psd": float(P[j]),
                    "power": band_power(f, P, max(fk - hw, 0.0), min(fk + hw, float(f[-1]))),
                    "contrast": float(P[j] / bg) if bg > 0 else float("nan"),
                    "is_peak": bool(0 < j < f.size - 1 and P[j] >= P[j - 1] and P[j] >= P[j + 1])})
    return out


def _spectrum_args(cfg_spectrum) -> dict:
    return dict(window=cfg_spectrum.window, segment_duration=cfg_spectrum.segment_duration,
                overlap=cfg_spectrum.overlap, band_low=cfg_spectrum.band_low,
                engine=cfg_spectrum.engine, threads=cfg_spectrum.threads)


def prepare(signal, fs: float, cfg_spectrum) -> tuple[np.ndarray, float]:
    """Cut the record at ``start_time`` and apply the sensor model if ``cfg_spectrum.sensor`` asks for it."""
    x = np.asarray(signal, dtype=float)
    i0 = int(math.ceil(cfg_spectrum.start_time * fs - 1e-9))
    if i0 >= x.size - 8:
        from ridgedyn.errors import UsageError

        raise UsageError(f"spectrum.start_time={cfg_spectrum.start_time:g} s leaves fewer than 8 of the "
                         f"{x.size} samples ({x.size / fs:g} s at {fs:g} Hz)")
    x = x[i0:]
    if cfg_spectrum.sensor == "biotac":
        from ridgedyn.analysis.sensor_model import SensorSpec, apply_sensor

        x, fs = apply_sensor(x, fs, SensorSpec.from_config(cfg_spectrum))
    return x, fs


def analyze(signal, fs: float, cfg_spectrum, *, unit: str = "Pa", return_psd: bool = False,
            ridge_frequency: float | None = None) -> dict:
    """Everything the spectrum outputs report about one signal.

    Parameters
    ----------
    signal : array_like, shape (n,)
        Samples in ``unit`` at ``fs`` Hz (from t = 0).
    fs : float
        Sample rate, Hz.
    cfg_spectrum : SpectrumConfig
        Band, Welch settings, start time, sensor model, FFT engine.
    unit : str
        Unit of the signal (``"Pa"`` for the pressure proxy); powers are in unit^2.
    return_psd : bool
        Also return the arrays ``frequency`` (Hz) and ``psd`` (unit^2/Hz).
    ridge_frequency : float, optional
        v / ridge_period (Hz); if given, the power within +-max(10 %, 2.5 df) of it and its
        harmonics are reported.

    Returns
    -------
    dict
        ``peak_frequency`` (Hz, strongest line; NaN if none), ``peak_psd``,
        ``band_power``, ``total_power`` (unit^2), ``band_fraction``, ``band_resolved``
        (:func:`band_resolved`; False warns, :class:`BandResolutionWarning`),
        ``spectral_centroid`` (Hz, whole spectrum), ``band_centroid``,
        ``pacinian_weighted_power`` (unit^2) with bounds, ``receptor_bands``,
        ``peaks``, ``harmonics`` (of the peak), ``rms``/``mean`` (unit),
        Welch settings, ``engine`` and ``units``.
    """
    from ridgedyn.analysis.fft import active_engine

    x, fs_used = prepare(signal, fs, cfg_spectrum)
    lo, hi = cfg_spectrum.band_low, cfg_spectrum.band_high
    check_band(lo, hi, fs_used)
    kw = _spectrum_args(cfg_spectrum)
    with fft_engine(cfg_spectrum.engine, cfg_spectrum.threads):
        engine = active_engine()
        f, P = psd(x, fs_used, **kw)
    df = float(f[1] - f[0])
    tot = total_power(f, P)
    bp = band_power(f, P, lo, hi)
    peaks = find_peaks(f, P, fmin=df)
    wlo, whi = pacinian.weight_bounds(f)
    nper = welch_segment(x.size, fs_used, cfg_spectrum.segment_duration, lo)
    receptor = {}
    if not band_resolved(lo, hi, df):
        need = min(0.5 * (hi - lo), lo if lo > 0 else math.inf)
        warnings.warn(f"the band {lo:g}-{hi:g} Hz is not resolved by a spectrum of df = {df:.4g} Hz ({nper} samples "
                      f"a segment of the {x.size}): it needs two cells across the band and its low edge at least one "
                      f"cell up, df <= {need:.4g} Hz, i.e. segments (spectrum.segment_duration) and a record of at "
                      f"least {1 / need:.4g} s; its power is reported but mixes in the neighbouring cells",
                      BandResolutionWarning, stacklevel=2)
    for name, (blo, bhi, _src) in BANDS.items():
        resolved = blo >= df and (bhi - blo) >= 2 * df and bhi <= fs_used / 2
        receptor[name] = {"band": [blo, bhi], "power": band_power(f, P, blo, min(bhi, f[-1])) if resolved else None,
                          "resolved": bool(resolved)}
    out = {
        "peak_frequency": peaks[0]["frequency"] if peaks else float("nan"),
        "peak_psd": peaks[0]["psd"] if peaks else float("nan"),
        "band": [lo, hi],
        "band_power": bp,
        "band_resolved": band_resolved(lo, hi, df),
        "total_power": tot,
        "band_fraction": bp / tot if tot > 0 else float("nan"),
        "spectral_centroid": spectral_centroid(f, P),
        "band_centroid": spectral_centroid(f, P, (lo, hi)),
        "pacinian_weighted_power": pacinian_weighted_power(f, P),
        "pacinian_weighted_power_bounds": [float(np.sum(P * wlo) * df), float(np.sum(P * whi) * df)],
        "receptor_bands": receptor,
        "peaks": peaks,
        "harmonics": harmonics(f, P, peaks[0]["frequency"]) if peaks else [],
        "mean": float(np.mean(x)),
        "rms": float(np.sqrt(np.mean((x - np.mean(x)) ** 2))),
        "fs": fs_used, "n_samples": int(x.size), "duration": x.size / fs_used, "df": df,
        "nperseg": nper, "window": cfg_spectrum.window, "overlap": cfg_spectrum.overlap,
        "start_time": cfg_spectrum.start_time, "sensor": cfg_spectrum.sensor, "engine": engine,
        "units": {"signal": unit, "psd": f"{unit}^2/Hz", "power": f"{unit}^2", "frequency": "Hz"},
    }
    if ridge_frequency is not None and ridge_frequency > 0:
        hw = max(0.1 * ridge_frequency, 2.5 * df)
        out["ridge_frequency"] = float(ridge_frequency)
        out["ridge_line_power"] = (band_power(f, P, max(ridge_frequency - hw, 0.0), ridge_frequency + hw)
                                   if ridge_frequency + hw <= f[-1] else float("nan"))
        out["ridge_harmonics"] = harmonics(f, P, ridge_frequency)
    if return_psd:
        out["frequency"] = f
        out["psd"] = P
    return out
