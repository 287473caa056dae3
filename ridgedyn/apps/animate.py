"""Animation of a run's saved fields: the ridged surface sticking and slipping, magnified.

Each frame draws the undeformed upper surface (grey), the deformed one
(``x + magnify * u``) and the contact nodes coloured by ``contact_state`` at
the nearest recorded time. ``contact_state`` is an integer variable whose
first dimension is a time and whose second runs over the contact nodes
(located by the ``contact_x``/``contact_y`` coordinates of a dynamic run, or
by count: the ridge apexes or every top node). Its codes are named by the CF
attributes ``flag_values`` / ``flag_meanings`` when present, else
:data:`DEFAULT_STATES`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

#: Contact-state codes assumed when the run does not name them.
DEFAULT_STATES = {0: "separated", 1: "stick", 2: "slip"}  # as ridgedyn.solvers.run writes them
_COLOURS = {"open": "0.6", "separated": "0.6", "stick": "tab:blue", "slip": "tab:red"}


def contact_states(ds, model):
    """The run's contact state resampled to the field times, and where the contact nodes are.

    The contact nodes are found from the coordinates ``contact_x``/``contact_y``
    (m) along the state's node dimension when the run has them (matched to the
    model's upper-surface nodes), else by count: ``n_ridges`` (apexes) or
    ``n_top`` (every upper-surface node).

    Returns
    -------
    codes : int array (n_field_times, n_nodes) or None
    cdofs : int array (n_nodes, 2) or None
        (x, y) DOFs of the contact nodes.
    names : dict code -> name
    """
    if "contact_state" not in ds or ds["contact_state"].ndim != 2:
        return None, None, DEFAULT_STATES
    cs = ds["contact_state"]
    tdim, ndim = cs.dims
    n = cs.sizes[ndim]
    cdofs = None
    if "contact_x" in ds.coords and "contact_y" in ds.coords and ds["contact_x"].dims == (ndim,):
        top = model.top
        loc = model.fe.basis.doflocs[:, top[:, 0]]
        cx, cy = np.asarray(ds["contact_x"].values), np.asarray(ds["contact_y"].values)
        d2 = (loc[0][None, :] - cx[:, None]) ** 2 + (loc[1][None, :] - cy[:, None]) ** 2
        j = np.argmin(d2, axis=1)
        if np.all(d2[np.arange(n), j] <= (1e-9 * model.geometry.width) ** 2):
            cdofs = top[j]
    if cdofs is None:
        cdofs = model.tips if n == model.n_ridges else model.top if n == model.top.shape[0] else None
    if cdofs is None:
        return None, None, DEFAULT_STATES
    t_state = np.asarray(cs[tdim].values, dtype=float) if tdim in cs.coords else np.arange(cs.sizes[tdim], dtype=float)
    t_field = np.asarray(ds["field_time"].values, dtype=float) if "field_time" in ds.coords \
        else np.arange(ds.sizes["field_time"], dtype=float)
    idx = np.clip(np.searchsorted(t_state, t_field), 0, t_state.size - 1)
    left = np.clip(idx - 1, 0, t_state.size - 1)
    idx = np.where(np.abs(t_state[left] - t_field) <= np.abs(t_state[idx] - t_field), left, idx)
    names = DEFAULT_STATES
    fv, fm = cs.attrs.get("flag_values"), cs.attrs.get("flag_meanings")
    if fv is not None and fm is not None:
        names = {int(v): str(m) for v, m in zip(np.atleast_1d(fv), str(fm).split())}
    return np.asarray(cs.values)[idx].astype(int), cdofs, names


def animate_run(ds, cfg, path: str | Path, *, magnify: float | None = None, fps: int = 15, model=None) -> Path:
    """Write a GIF (pillow) or MP4 (ffmpeg) animation of the deforming ridges.

    Parameters
    ----------
    ds : xarray.Dataset
        With ``field_u`` (``field_time``, ``dof``) in m; optional ``contact_state``.
    cfg : Config
    path : path
        ``.gif`` or ``.mp4``.
    magnify : float, optional
        Displacement magnification (default: the largest displacement is drawn
        as a quarter of a ridge width).
    fps : int
        Frames per second.

    Returns
    -------
    Path
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib import animation

    from ridgedyn.errors import UsageError
    from ridgedyn.files import atomic_write
    from ridgedyn.fem.model import build_model

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("gif", "mp4"):
        raise UsageError(f"animation format must be gif or mp4, got {path.suffix!r}")
    if fmt == "mp4" and not animation.writers.is_available("ffmpeg"):
        raise UsageError("--format mp4 needs ffmpeg on PATH; use --format gif")
    model = model or build_model(cfg)
    U = np.asarray(ds["field_u"].transpose("field_time", "dof").values, dtype=float)
    times = np.asarray(ds["field_time"].values, dtype=float) if "field_time" in ds.coords else np.arange(len(U))
    if U.shape[0] == 0:
        raise UsageError("the run saved no field snapshots (field_time is empty)")
    top = model.top
    X = model.fe.basis.doflocs[:, top[:, 0]]
    umax = float(np.max(np.abs(U[:, top]))) if top.size else 0.0
    if magnify is None:
        magnify = 0.25 * cfg.geometry.ridge_period / umax if umax > 0 else 1.0
    codes, cdofs, names = contact_states(ds, model)
    cdofs = model.tips if cdofs is None else cdofs
    C = model.fe.basis.doflocs[:, cdofs[:, 0]]

    mm = 1e3
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(X[0] * mm, X[1] * mm, color="0.8", lw=1, label="undeformed")
    (line,) = ax.plot([], [], color="k", lw=1.2, label=f"deformed (x{magnify:.3g})")
    scat = ax.scatter(C[0] * mm, C[1] * mm, s=18, c=["0.6"] * C.shape[1], zorder=3)
    for code, name in names.items():
        ax.scatter([], [], s=18, color=_COLOURS.get(name, f"C{code % 10}"), label=name)
    pad = 0.3 * cfg.geometry.ridge_period * mm
    ax.set_xlim(X[0].min() * mm - pad, X[0].max() * mm + pad)
    ax.set_ylim(X[1].min() * mm - 3 * pad, X[1].max() * mm + 3 * pad)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(loc="lower right", fontsize=7, ncol=2)
    title = ax.set_title("")
    fig.tight_layout()

    def frame(k):
        u = U[k]
        line.set_data((X[0] + magnify * u[top[:, 0]]) * mm, (X[1] + magnify * u[top[:, 1]]) * mm)
        pos = np.column_stack([C[0] + magnify * u[cdofs[:, 0]], C[1] + magnify * u[cdofs[:, 1]]]) * mm
        scat.set_offsets(pos)
        if codes is not None:
            scat.set_color([_COLOURS.get(names.get(int(c), ""), f"C{int(c) % 10}") for c in codes[k]])
        title.set_text(f"t = {times[k] * 1e3:.3f} ms")
        return line, scat, title

    anim = animation.FuncAnimation(fig, frame, frames=U.shape[0], blit=False)
    writer = animation.PillowWriter(fps=fps) if fmt == "gif" else animation.FFMpegWriter(fps=fps)

    def _write(tmp: Path):
        real = tmp.with_suffix(f".{fmt}")  # the writers pick the format from the suffix
        try:
            anim.save(real, writer=writer)
            real.replace(tmp)
        finally:
            real.unlink(missing_ok=True)

    try:
        return atomic_write(path, _write)
    finally:
        plt.close(fig)
