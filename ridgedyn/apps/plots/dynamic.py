"""Figures of a dynamic run, from its Dataset only: forces and pressure vs time, contact-state raster, energies."""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

STATE_COLOURS = ["0.85", "tab:blue", "tab:red"]   # separated, stick, slip


def plot_forces(ds):
    """Total normal and friction force (N) and the pressure proxies (Pa) against time (ms)."""
    t = ds["time"].values * 1e3
    fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    ax[0].plot(t, ds["normal_force"].values, lw=0.8)
    ax[0].set_ylabel("normal force (N)")
    ax[1].plot(t, ds["friction_force"].values, lw=0.8, color="tab:orange")
    ax[1].set_ylabel("friction force (N)")
    ax[2].plot(t, ds["pressure"].values, lw=0.8, color="k", label="core (whole base)")
    if "base_sensor_pressure" in ds:
        ax[2].plot(t, ds["base_sensor_pressure"].values, lw=0.6, color="tab:green", alpha=0.8, label="base sensor")
    ax[2].set_ylabel("pressure (Pa)")
    ax[2].set_xlabel("time (ms)")
    ax[2].legend(loc="lower right", fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle(f"dynamic run: dt = {ds.attrs['dt'] * 1e6:.3g} us, {ds.attrs['steps']} steps")
    fig.tight_layout()
    return fig


#: the contact raster's largest height (in), legend and axes apart
RASTER_HEIGHT = 7.0


def plot_contact_raster(ds):
    """Contact state of every contact node (rows, left to right) against time: separated / stick / slip.

    The raster is at most :data:`RASTER_HEIGHT` inches tall (0.18 in a node below that): at the saved 130 dpi every
    node keeps a row of its own up to about 900 nodes, where a height growing with the nodes made the fingertip
    preset's figure some 300 inches tall."""
    st = ds["contact_state"].values.T
    t = ds["time"].values * 1e3
    fig, ax = plt.subplots(figsize=(9, min(0.18 * st.shape[0], RASTER_HEIGHT) + 1.8))
    ax.imshow(st, aspect="auto", interpolation="nearest", cmap=ListedColormap(STATE_COLOURS), vmin=-0.5, vmax=2.5,
              extent=[t[0], t[-1] if t.size > 1 else t[0] + 1e-3, st.shape[0] - 0.5, -0.5])
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("contact node (left to right)")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in STATE_COLOURS]
    ax.legend(handles, ["separated", "stick", "slip"], loc="upper right", fontsize=8, ncol=3)
    fig.tight_layout()
    return fig


def plot_energies(ds):
    """Energies (J) and the balance error against time."""
    t = ds["time"].values * 1e3
    fig, ax = plt.subplots(figsize=(9, 4))
    e0 = float(ds.attrs.get("initial_energy", 0.0))
    for k in ("kinetic", "strain", "damping_dissipated", "friction_dissipated", "impact_dissipated", "external_work"):
        ax.plot(t, ds[k].values, lw=0.9, label=k)
    bal = (ds["kinetic"] + ds["strain"] + ds["damping_dissipated"] + ds["friction_dissipated"]
           + ds["impact_dissipated"] - ds["external_work"]).values - e0
    ax.plot(t, bal, "k--", lw=0.8, label="balance error")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("energy (J)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
