"""Thesis-style figures of a cascade run, from its Dataset only (no solver is re-run).

Figures (Figures 8, 9, 10-like and 14 of the thesis): horizontal tip
displacement and Ft/Fn versus surface displacement (slip wavelength and
transition marked), tip normal force versus surface displacement, and the sum
of tip normal forces versus iteration.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ridgedyn.results.io import save_figure


def _fig(w=7.0, h=4.2):
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=(w, h))


def _colors(n):
    import matplotlib.pyplot as plt
    return plt.cm.viridis(np.linspace(0, 1, max(n, 2)))


def _mark(ax, summ):
    if summ is None:
        return
    tr = summ.get("transition_distance")
    if tr is not None:
        ax.axvline(tr * 1e6, color="k", ls="--", lw=0.8)
        ax.text(tr * 1e6, ax.get_ylim()[1], " transition", va="top", fontsize=8)
    lam = summ.get("slip_wavelength")
    if lam is not None and tr is not None:
        y = ax.get_ylim()[0] + 0.06 * np.diff(ax.get_ylim())[0]
        ax.annotate("", xy=((tr + lam) * 1e6, y), xytext=(tr * 1e6, y),
                    arrowprops=dict(arrowstyle="<->", lw=1.0))
        ax.text((tr + lam / 2) * 1e6, y, f" $\\lambda$={lam*1e6:.2f} um", va="bottom", ha="center", fontsize=8)


def _per_ridge(ax, x, Y, ridges, label_every=None):
    n = Y.shape[1]
    cols = _colors(n)
    label_every = label_every or max(1, n // 5)
    for k in range(n):
        lab = f"tip {ridges[k]}" if (k % label_every == 0 or k == n - 1) else None
        ax.plot(x, Y[:, k], color=cols[k], lw=0.9, label=lab)
    ax.legend(fontsize=7, ncol=2, loc="best")
    ax.grid(alpha=0.3)


def _per_ridge_figure(ds, var: str, scale: float, ylabel: str, summ=None, mark: bool = True):
    """One curve per ridge of ``ds[var] * scale`` against the surface displacement (um)."""
    fig, ax = _fig()
    _per_ridge(ax, ds["surface_displacement"].values * 1e6, ds[var].values * scale, ds["ridge"].values)
    ax.set_xlabel("surface displacement disp_u (um)")
    ax.set_ylabel(ylabel)
    if mark:
        _mark(ax, summ)
    return fig


def figure_tip_displacement(ds, summ=None):
    """Horizontal tip displacement u (um) versus surface displacement (um) (thesis Figure 8)."""
    return _per_ridge_figure(ds, "tip_u", 1e6, "horizontal tip displacement u (um)", summ)


def figure_force_ratio(ds, summ=None):
    """Ft/Fn of every tip versus surface displacement (thesis Figure 9)."""
    return _per_ridge_figure(ds, "force_ratio", 1.0, "Ft/Fn", summ)


def figure_normal_force(ds, summ=None):
    """Tip normal force Fn (N, compression positive) versus surface displacement."""
    return _per_ridge_figure(ds, "tip_fn", 1.0, "tip normal force Fn (N, > 0 presses)", mark=False)


def figure_sum_normal_force(ds, summ=None, label=None, ax=None):
    """Sum of the tip normal forces (N) versus iteration (thesis Figures 14 and 20)."""
    fig = None
    if ax is None:
        fig, ax = _fig()
    ax.plot(ds["iteration"].values, ds["tip_fn"].sum("ridge").values, lw=1.0, label=label)
    ax.set_xlabel("iteration")
    ax.set_ylabel("sum of tip normal forces Fn (N, > 0 presses)")
    ax.grid(alpha=0.3)
    return fig


FIGURES = {
    "tip_displacement": figure_tip_displacement,
    "force_ratio": figure_force_ratio,
    "normal_force": figure_normal_force,
    "sum_normal_force": figure_sum_normal_force,
}


def write_figures(ds, out_dir, summ: dict | None = None, prefix: str = "") -> list[Path]:
    """Write every figure of :data:`FIGURES` as ``out_dir/<prefix><name>.png``; returns the paths."""
    from quasistatic.results import summary

    out = Path(out_dir)
    summ = summary(ds) if summ is None else summ
    paths = []
    for name, fn in FIGURES.items():
        paths.append(save_figure(fn(ds, summ), out / f"{prefix}{name}.png"))
    return paths
