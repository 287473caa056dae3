"""Figure of a sweep: the main summary metric over the first one or two swept parameters."""
from __future__ import annotations

import json

import numpy as np


def main_metric(ds) -> str | None:
    """The first scalar summary metric recorded in a combined sweep (``None`` if none)."""
    names = json.loads(ds.attrs.get("summary_metrics", "[]"))
    return names[0] if names else None


def _axis(ds, dim):
    vals = np.asarray(ds[dim].values)
    if vals.dtype.kind in "biuf":
        return vals.astype(float), None
    return np.arange(vals.size, dtype=float), [str(v) for v in vals]


def plot_sweep(ds, metric: str):
    """Plot ``metric`` of a combined sweep dataset (:func:`ridgedyn.apps.sweep.combine_points`).

    One swept parameter (or zip mode): the metric against the first
    parameter, failed points marked with a cross. Two or more: a colour map
    over the first two parameters, the others held at their first value.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    dims = json.loads(ds.attrs.get("sweep_dims", "[]"))
    da = ds[metric]
    status = ds["status"]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    if dims == ["point"] or len(dims) == 1:
        if dims == ["point"]:
            keys = json.loads(ds.attrs.get("sweep_params", "{}")) or {}
            xname = next(iter(keys), "point") if keys else "point"
            xname = xname if xname in ds.coords else "point"
        else:
            xname = dims[0]
        x, labels = _axis(ds, xname)
        y = np.asarray(da.values, dtype=float).ravel()
        order = np.argsort(x, kind="stable")
        ax.plot(x[order], y[order], "o-", color="C0")
        bad = np.asarray(status.values).ravel() != 0
        if bad.any():
            ax.plot(x[bad], np.zeros(bad.sum()) if np.all(np.isnan(y)) else np.full(bad.sum(), np.nanmin(y)),
                    "x", color="C3", label="failed")
            ax.legend()
        if labels:
            ax.set_xticks(x, labels)
        ax.set_xlabel(xname)
        ax.set_ylabel(metric)
    else:
        d0, d1 = dims[0], dims[1]
        sel = {d: 0 for d in dims[2:]}
        z = np.asarray(da.isel(sel).transpose(d1, d0).values, dtype=float)
        x, xl = _axis(ds, d0)
        y, yl = _axis(ds, d1)
        mesh = ax.pcolormesh(np.arange(x.size), np.arange(y.size), z, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=metric)
        ax.set_xticks(np.arange(x.size), xl or [f"{v:.3g}" for v in x], rotation=45)
        ax.set_yticks(np.arange(y.size), yl or [f"{v:.3g}" for v in y])
        bad = np.asarray(status.isel(sel).transpose(d1, d0).values) != 0
        iy, ix = np.nonzero(bad)
        if ix.size:
            ax.plot(ix, iy, "x", color="C3", ms=10, label="failed")
            ax.legend(loc="upper right")
        ax.set_xlabel(d0)
        ax.set_ylabel(d1)
        if sel:
            ax.set_title(", ".join(f"{d}={ds[d].values[0]!r}" for d in sel), fontsize=9)
    fig.tight_layout()
    return fig
