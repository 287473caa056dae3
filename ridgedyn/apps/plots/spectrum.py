"""Spectrum figures: PSD with band and peaks, spectrogram, overlaid spectra."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _positive(f, P):
    m = (f > 0) & (P > 0)
    return f[m], P[m]


def _finish_psd(fig, ax, marks, unit: str, title: str, first_color: int):
    """Frequency marks (dashed), labels, grid and legend of a PSD figure."""
    for j, (lab, fr) in enumerate((marks or {}).items()):
        ax.axvline(fr, ls="--", lw=0.9, color=f"C{first_color + j}", label=lab)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"PSD ({unit}$^2$/Hz)")
    ax.set_title(title)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_psd(f, P, band, peaks=(), unit: str = "Pa", title: str = "", marks: dict | None = None):
    """PSD on log-log axes, the band of interest shaded, peaks marked.

    Parameters
    ----------
    f, P : ndarray, shape (nf,)
        Frequencies (Hz) and PSD (unit^2/Hz).
    band : (float, float)
        Shaded band, Hz.
    peaks : sequence of dict
        As returned by :func:`ridgedyn.analysis.spectra.find_peaks`.
    marks : dict, optional
        ``{label: frequency}`` drawn as vertical dashed lines (e.g. v/ridge_period).
    """
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ff, pp = _positive(np.asarray(f), np.asarray(P))
    ax.loglog(ff, pp, lw=1.0, color="C0")
    ax.axvspan(band[0] if band[0] > 0 else ff[0], band[1], color="C1", alpha=0.15,
               label=f"band {band[0]:g}-{band[1]:g} Hz")
    for i, pk in enumerate(peaks[:5]):
        ax.plot(pk["frequency"], pk["psd"], "v", color="C3", ms=7, label="peaks" if i == 0 else None)
        ax.annotate(f"{pk['frequency']:.0f} Hz", (pk["frequency"], pk["psd"]), textcoords="offset points",
                    xytext=(4, 6), fontsize=8)
    return _finish_psd(fig, ax, marks, unit, title, first_color=4)


def plot_spectrogram(f, t, S, unit: str = "Pa", title: str = "", fmax: float | None = None):
    """Spectrogram in dB re 1 unit^2/Hz; f (nf,) Hz, t (nt,) s, S (nf, nt)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    S = np.asarray(S)
    floor = max(S.max(), 1e-300) * 1e-12
    im = ax.pcolormesh(t * 1e3, f, 10 * np.log10(np.maximum(S, floor)), shading="auto", cmap="viridis")
    if fmax:
        ax.set_ylim(0, fmax)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title(title)
    fig.colorbar(im, ax=ax, label=f"PSD (dB re 1 {unit}$^2$/Hz)")
    fig.tight_layout()
    return fig


def plot_compare(curves: dict, band, unit: str = "Pa", title: str = "", marks: dict | None = None):
    """Overlaid PSDs: ``curves`` = {label: (f, P)}."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, (lab, (f, P)) in enumerate(curves.items()):
        ff, pp = _positive(np.asarray(f), np.asarray(P))
        ax.loglog(ff, pp, lw=1.0, color=f"C{i}", label=lab)
    ax.axvspan(max(band[0], 1e-3), band[1], color="0.5", alpha=0.12, label=f"band {band[0]:g}-{band[1]:g} Hz")
    return _finish_psd(fig, ax, marks, unit, title, first_color=5)
