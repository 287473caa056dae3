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

from ridgedyn.analysis.lines import (FOLD_FLAG, KEPT_POWER_FLAG, explain_peaks, harmonic_sources, mode_sources,
                                     texture_sources)
from ridgedyn.physics.contact import SEPARATED, STICK
from ridgedyn.solvers.sampling import interval_mean_response

__all__ = ["held_nodes", "record_fold", "explain_run_spectrum", "format_lines", "TOUCH_SHARE", "N_MODES"]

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


def record_fold(ds, res: dict):
    """``(fs, gain)`` of the record a spectrum ``res`` was taken from, for :func:`ridgedyn.analysis.lines.explain_peaks`,
    or None when the spectrum is not of a run's own record.

    ``res["recording"]`` (:func:`ridgedyn.apps.spectrum_report.recording`) says how the signal was recorded:
    interval means keep ``|H(f)|`` of a component at ``f`` (:func:`ridgedyn.solvers.sampling.interval_mean_response`,
    from the run's ``dt`` and ``steps_per_sample``), instantaneous samples all of it. A spectrum analysed at another
    rate than the run's ``sample_rate`` (a sensor channel, resampled and filtered) gives None, as does one of unknown
    recording.
    """
    how = res.get("recording")
    fs = float(ds.attrs.get("sample_rate", 0.0)) if ds is not None else 0.0
    if how not in ("mean", "instant") or not fs > 0 or abs(float(res.get("fs", 0.0)) - fs) > 1e-9 * fs:
        return None
    if how == "instant":
        return fs, lambda f: np.ones(np.shape(f))
    dt, n_sub = float(ds.attrs["dt"]), int(ds.attrs["steps_per_sample"])
    return fs, lambda f: np.abs(interval_mean_response(f, dt, n_sub))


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
        ``ridge_frequency`` (Hz), ``lines`` (:func:`ridgedyn.analysis.lines.explain_peaks`, with ``fold_from``,
        ``fold_gain`` and ``kept_power`` when the spectrum is of the run's own record: :func:`record_fold`).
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
                                   ridges=(cfg.geometry.n_ridges, 1.0 / fr) if fr > 0 else None,
                                   fold=record_fold(ds, res))}


def format_lines(report: dict, unit: str = "Pa") -> list[str]:
    """One text line per spectral line of :func:`explain_run_spectrum`'s report, strongest first."""
    rows = []
    for r in report["lines"]:
        src = ", ".join(r["sources"]) if r["sources"] else "unexplained"
        gain = f", ridge array gain {r['ridge_array_gain']:.2f}" if "ridge_array_gain" in r else ""
        kept = f", {r['kept_power']:.2f} of the signal's" if r.get("kept_power", 1.0) < KEPT_POWER_FLAG else ""
        fold = (f"; or folded from {r['fold_from']:.0f} Hz (the record keeps {r['fold_gain'] ** 2:.2f} of the power "
                f"there)" if r.get("fold_gain", 0.0) >= FOLD_FLAG else "")
        rows.append(f"{r['frequency']:8.1f} Hz  {r['share'] * 100:5.1f} % of the power "
                    f"({r['power']:.3g} {unit}^2{kept}{gain}): {src}{fold}")
    return rows
