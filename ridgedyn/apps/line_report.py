"""The line-by-line account of a run's spectrum: which line comes from the texture, the ridges or a mode.

:func:`explain_run_spectrum` takes a dynamic run (its dataset and configuration) and a spectrum
analysis of one of its signals, computes the modes of the skin on its core with the run's contact
held (the nodes touching in most of the analysed window, held normal to the surface while they
mostly slide, held in both directions while they mostly stick; :mod:`ridgedyn.physics.held_modes`),
and matches the strongest peaks against them, the texture's lines and the ridge harmonics
(:mod:`ridgedyn.analysis.lines`).
"""
from __future__ import annotations

import numpy as np

from ridgedyn.analysis.lines import explain_peaks, harmonic_sources, mode_sources, texture_sources
from ridgedyn.physics.contact import SEPARATED, STICK

__all__ = ["held_nodes", "explain_run_spectrum", "format_lines", "TOUCH_SHARE", "N_MODES"]

#: A contact node is held in the modes if it touches in more than this share of the analysed samples.
TOUCH_SHARE = 0.5
#: Held-contact modes computed (the lowest).
N_MODES = 6


def held_nodes(ds, start_time: float) -> tuple[np.ndarray, str]:
    """``(nodes, hold)``: contact nodes touching in more than :data:`TOUCH_SHARE` of the samples from
    ``start_time`` (s), and ``"normal"`` if they mostly slide there, ``"both"`` if they mostly stick."""
    t = np.asarray(ds["time"].values, float)
    st = np.asarray(ds["contact_state"].values)[t - t[0] >= start_time - 1e-12]
    if st.shape[0] == 0:
        return np.zeros(0, np.int64), "normal"
    nodes = np.nonzero((st != SEPARATED).mean(axis=0) > TOUCH_SHARE)[0]
    touching = st[:, nodes]
    stick = float((touching == STICK).sum()) / max(float((touching != SEPARATED).sum()), 1.0)
    return nodes.astype(np.int64), ("both" if stick > 0.5 else "normal")


def explain_run_spectrum(ds, cfg, res: dict, n_peaks: int = 8, n_modes: int = N_MODES, model=None) -> dict:
    """The held-contact modes of a run and the account of its spectrum's strongest peaks.

    Parameters
    ----------
    ds : xarray.Dataset
        A dynamic run (``time``, ``contact_state``).
    cfg : Config
        The run's configuration.
    res : dict
        A spectrum analysis with its PSD (``frequency``, ``psd``, ``peaks``;
        :func:`ridgedyn.analysis.spectra.analyze` with ``return_psd=True``).
    n_peaks, n_modes : int
        Peaks to explain; held-contact modes to compute.
    model : SkinModel, optional
        The run's assembled model (built from ``cfg`` if not given).

    Returns
    -------
    dict
        ``held_contact_modes`` (Hz), ``held_nodes`` (count), ``hold`` (``"normal"`` or ``"both"``),
        ``ridge_frequency`` (Hz), ``lines`` (:func:`ridgedyn.analysis.lines.explain_peaks`).
    """
    from ridgedyn.fem.model import build_model
    from ridgedyn.physics.held_modes import held_contact_frequencies
    from ridgedyn.physics.viscoelastic import from_material
    from ridgedyn.solvers.explicit.setup import contact_dofs

    f, P = np.asarray(res["frequency"]), np.asarray(res["psd"])
    fmax = float(f[-1])
    v = cfg.scan.velocity
    model = build_model(cfg) if model is None else model
    cd = contact_dofs(model, cfg.contact.nodes)
    nodes, hold = held_nodes(ds, cfg.spectrum.start_time)
    if cd.shape[0] != ds.sizes.get("contact", -1):
        raise ValueError(f"the run has {ds.sizes.get('contact')} contact nodes, its configuration's mesh "
                         f"{cd.shape[0]}: not the run of this configuration")
    held = cd[nodes, 1] if hold == "normal" else cd[nodes].ravel()
    modes = held_contact_frequencies(model, cfg, held, n_modes, series=from_material(cfg.material))
    sources = texture_sources(cfg.surface, v, fmax)
    fr = v / cfg.geometry.ridge_period if v > 0 and cfg.geometry.ridge_profile != "flat" else 0.0
    sources += harmonic_sources("ridge", fr, fmax, "ridge", "v/P")
    sources += mode_sources(modes)
    return {"held_contact_modes": [float(x) for x in modes], "held_nodes": int(nodes.size), "hold": hold,
            "ridge_frequency": fr,
            "lines": explain_peaks(f, P, res["peaks"], sources, n_peaks,
                                   ridges=(cfg.geometry.n_ridges, 1.0 / fr) if fr > 0 else None)}


def format_lines(report: dict, unit: str = "Pa") -> list[str]:
    """One text line per spectral line of :func:`explain_run_spectrum`'s report, strongest first."""
    rows = []
    for r in report["lines"]:
        src = ", ".join(r["sources"]) if r["sources"] else "unexplained"
        gain = f", ridge array gain {r['ridge_array_gain']:.2f}" if "ridge_array_gain" in r else ""
        rows.append(f"{r['frequency']:8.1f} Hz  {r['share'] * 100:5.1f} % of the power ({r['power']:.3g} {unit}^2{gain}): "
                    f"{src}")
    return rows
