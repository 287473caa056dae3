"""Spectrum reports of run files: analyse one signal, write spectrum.csv/.json and figures, compare runs.

Used by the ``spectrum``/``compare`` commands and by the main job (``ridgedyn run``).
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from ridgedyn.config import Config, ConfigError, from_dict
from ridgedyn.solvers.sampling import SIGNALS


def stored_config(ds) -> Config | None:
    """The configuration recorded in a run file's attributes, or None (absent or not valid here)."""
    text = ds.attrs.get("config") if ds is not None else None
    if not text:
        return None
    try:
        return from_dict(json.loads(text))
    except (ConfigError, ValueError, TypeError) as exc:
        warnings.warn(f"the run file's stored configuration is not usable ({exc}); using the defaults", RuntimeWarning)
        return None


class InstantRecordWarning(UserWarning):
    """A dynamic run's signal holds values at the sample times: content above its Nyquist frequency is folded into
    its spectrum (docs/theory/sampling.md)."""


def recording(ds, name: str) -> str | None:
    """How a dynamic run file recorded its variable ``name``: ``"mean"`` (interval means,
    :mod:`ridgedyn.solvers.sampling`), ``"instant"`` (values at the sample times), or None for a file that is not
    a dynamic run (no ``solver`` attribute)."""
    if ds is None or "solver" not in ds.attrs:
        return None
    if name not in SIGNALS:   # the contact fields, energies and positions: always the state at the sample times
        return "instant"
    return str(ds.attrs.get("sampling", "instant"))   # a file written before the interval means holds instants


def warn_instant_record(ds, sig, stacklevel: int = 3) -> str | None:
    """:func:`recording` of the signal ``sig`` (:class:`ridgedyn.analysis.signals.Signal`, taken from ``ds``), with an
    :class:`InstantRecordWarning` when it is ``"instant"`` (attributed ``stacklevel`` frames up)."""
    name, fs = sig.name.split("[")[0], sig.fs   # the variable's name, without the "[probe=0]" of its selection
    how = recording(ds, name)
    if how == "instant":
        fix = ("rerun with dynamic.sampling = 'mean', the default" if name in SIGNALS else
               f"only {', '.join(SIGNALS)} are recorded as interval means; raise dynamic.sample_rate to see above it")
        warnings.warn(InstantRecordWarning(
            f"{name} holds values at the sample times, not interval means: its content above the Nyquist frequency "
            f"{fs / 2:g} Hz is folded into this spectrum ({fix}; docs/theory/sampling.md)"), stacklevel=stacklevel)
    return how


def ridge_frequency(cfg: Config | None) -> float | None:
    """v / ridge_period (Hz) of a run's configuration; None without one or at zero speed."""
    if cfg is None or cfg.scan.velocity <= 0:
        return None
    return cfg.scan.velocity / cfg.geometry.ridge_period


def load_run_signal(path: str, name: str, select: dict):
    """(Signal, Dataset or None) from a netCDF run file or a CSV."""
    from ridgedyn.analysis.signals import from_dataset, load_csv, load_dataset

    if Path(path).suffix.lower() in (".csv", ".txt"):
        return load_csv(path, name=name), None
    ds = load_dataset(path)
    return from_dataset(ds, name, select, source=path), ds


def _unit(sig) -> str:
    return sig.unit if sig.unit not in ("?", "") else "unit"


def analyze_signal(sig, cfg: Config, ridge_f: float | None, ds=None, return_psd: bool = True) -> dict:
    """:func:`ridgedyn.analysis.spectra.analyze` of the signal ``sig``, with its ``signal``, ``source`` and
    ``recording`` (:func:`warn_instant_record` of ``ds``, the run file it was taken from; None for a CSV)."""
    from ridgedyn.analysis.spectra import analyze

    res = analyze(sig.values, sig.fs, cfg.spectrum, unit=_unit(sig), return_psd=return_psd, ridge_frequency=ridge_f)
    res["signal"] = sig.name
    res["source"] = sig.source
    res["recording"] = warn_instant_record(ds, sig, stacklevel=4)
    if ds is not None and sig.name == "friction_force":   # what the small-slope contact leaves out of it
        from ridgedyn.apps.slope_share import check_friction_spectrum

        run_cfg = stored_config(ds) if ds.attrs.get("config") else cfg   # a run not yet written: the caller's
        res["normal_share_ratio"] = check_friction_spectrum(ds, run_cfg, cfg.spectrum, res["band_power"], stacklevel=4)
    return res


def write_spectrum_outputs(sig, res: dict, out: Path, cfg: Config, ridge_f: float | None,
                           modes: list[float] | None = None) -> dict:
    from ridgedyn.files import write_csv, write_json
    from ridgedyn.results.io import save_figure
    from ridgedyn.analysis.spectra import prepare, spectrogram

    unit = _unit(sig)
    f, P = res.pop("frequency"), res.pop("psd")
    write_csv(out / "spectrum.csv", {"frequency_Hz": f, f"psd_{unit}2_per_Hz": P},
              header_note=f"Welch PSD of {sig.name} from {sig.source} ({unit}^2/Hz), df = {res['df']:.6g} Hz")
    write_json(out / "spectrum.json", res, cfg)
    if cfg.output.figures:
        from ridgedyn.apps.plots.spectrum import plot_psd, plot_spectrogram

        marks = {f"v/ridge_period = {ridge_f:.0f} Hz": ridge_f} if ridge_f and ridge_f < f[-1] else {}
        if modes and 0 < modes[0] < f[-1]:
            marks[f"lowest held-contact mode {modes[0]:.0f} Hz"] = modes[0]
        title = (f"{sig.name}: peak {res['peak_frequency']:.0f} Hz, band fraction {res['band_fraction']:.3f}"
                 if np.isfinite(res["peak_frequency"]) else f"{sig.name}: no spectral line found")
        save_figure(plot_psd(f, P, res["band"], res["peaks"], unit=unit, title=title, marks=marks), out / "spectrum.png")
        x, fs = prepare(sig.values, sig.fs, cfg.spectrum)
        if x.size >= 16:
            fr, t, S = spectrogram(x, fs, engine=cfg.spectrum.engine, threads=cfg.spectrum.threads)
            save_figure(plot_spectrogram(fr, t + cfg.spectrum.start_time, S, unit=unit, title=f"{sig.name} spectrogram",
                                         fmax=min(fs / 2, max(4 * res["band"][1], 2000.0))), out / "spectrogram.png")
        else:
            warnings.warn(f"{sig.name}: {x.size} samples are too few for a spectrogram (16 needed); "
                          "spectrogram.png not written", RuntimeWarning, stacklevel=2)
    return res


def write_spectrum(ds, signal_name: str, out_dir, cfg: Config, select: dict | None = None,
                   explain: bool = False, model=None) -> dict:
    """Analyse one signal of a run dataset and write the spectrum outputs.

    Parameters
    ----------
    ds : xarray.Dataset
        Run result with a ``time`` coordinate (s) and the variable ``signal_name``.
    signal_name : str
        e.g. ``"pressure"`` (Pa), ``"friction_force"``, ``"normal_force"`` (N).
    out_dir : path
        Folder receiving ``spectrum.csv``, ``spectrum.json``, ``spectrum.png``, ``spectrogram.png``.
    cfg : Config
        Its ``[spectrum]`` section sets the analysis; ``scan.velocity`` /
        ``geometry.ridge_period`` mark the ridge frequency.
    explain : bool
        Also say where each strong line comes from (texture, ridges, held-contact modes of the skin
        on its core; :func:`ridgedyn.apps.line_report.explain_run_spectrum`): ``spectrum.json`` then
        has ``lines``, ``held_contact_modes``, ``held_nodes`` and ``hold``.
    model : SkinModel, optional
        The run's assembled model (``explain`` needs it; built from ``cfg`` if not given).

    Returns
    -------
    dict
        The contents of ``spectrum.json`` (see :func:`ridgedyn.analysis.spectra.analyze`), with ``recording``
        (:func:`recording`). A signal recorded at the sample times warns (:class:`InstantRecordWarning`).
    """
    from ridgedyn.files import ensure_output_dir
    from ridgedyn.analysis.signals import from_dataset

    out = ensure_output_dir(out_dir)
    sig = from_dataset(ds, signal_name, select, source="run")
    rf = ridge_frequency(cfg)
    res = analyze_signal(sig, cfg, rf, ds)
    if explain:
        from ridgedyn.apps.line_report import explain_run_spectrum

        res.update(explain_run_spectrum(ds, cfg, res, model=model))
    return write_spectrum_outputs(sig, res, out, cfg, rf, res.get("held_contact_modes"))


def mean_normal_force(ds, cfg: Config, fs_hint: float) -> float | None:
    if ds is None or "normal_force" not in ds.data_vars or ds["normal_force"].dims != ("time",):
        return None
    t = np.asarray(ds["time"].values, dtype=float)
    fn = np.asarray(ds["normal_force"].values, dtype=float)
    sel = t - t[0] >= cfg.spectrum.start_time - 0.5 / fs_hint
    return float(np.mean(fn[sel])) if np.any(sel) else None


def compare_runs(paths, signal_name: str, cfg: Config, select: dict | None = None) -> list[dict]:
    """Analyse ``signal_name`` of every run with the same ``cfg.spectrum``; one dict per run (PSD included)."""
    rows = []
    for p in paths:
        sig, ds = load_run_signal(str(p), signal_name, dict(select or {}))
        rf = ridge_frequency(stored_config(ds)) if ds is not None else None
        res = analyze_signal(sig, cfg, rf, ds)
        fn = mean_normal_force(ds, cfg, sig.fs)
        res["mean_normal_force"] = fn
        res["band_power_per_fn2"] = res["band_power"] / fn ** 2 if fn else None
        res["total_power_per_fn2"] = res["total_power"] / fn ** 2 if fn else None
        res["label"] = Path(p).stem if Path(p).stem != "run" else str(Path(p).parent.name or p)
        rows.append(res)
    return rows


