"""Mesh figure."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_mesh(model, zoom_ridges: int = 3):
    """Whole mesh (top) and a zoom on the first ``zoom_ridges`` ridges (bottom), apexes marked."""
    m = model.skin.mesh
    g = model.geometry
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5))
    for ax in axes:
        ax.triplot(m.p[0] * 1e3, m.p[1] * 1e3, m.t.T, lw=0.3, color="0.3")
        ax.plot(m.p[0, model.skin.apex_nodes] * 1e3, m.p[1, model.skin.apex_nodes] * 1e3, "r^", ms=4, label="tips")
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    axes[0].set_title(f"{g.n_ridges} ridges, profile {g.profile}: {m.nvertices} vertices, {m.nelements} P2 elements, "
                      f"min angle {model.skin.min_angle:.1f} deg")
    x1 = zoom_ridges * g.ridge_period * 1e3
    axes[1].set_xlim(0, x1)
    axes[1].set_ylim((g.skin_thickness - 0.6 * g.ridge_period) * 1e3, (g.skin_thickness + 1.3 * g.ridge_height) * 1e3
                     if g.profile != "flat" else (g.skin_thickness + 0.05 * g.ridge_period) * 1e3)
    axes[1].legend(loc="lower right")
    fig.tight_layout()
    return fig
