"""``ridgedyn spectrum`` and ``ridgedyn compare``: vibration spectra of run files (or any time signal).

``spectrum RUN.nc`` writes ``spectrum.csv`` (frequency, PSD), ``spectrum.json``
(peak frequency, band power, total power, band fraction, spectral centroid,
Pacinian-weighted power, ...), ``spectrum.png`` and ``spectrogram.png``.
``compare A.nc B.nc ...`` overlays the spectra and tabulates band powers, also
normalised by the mean normal force squared.

Spectrum settings: the ``--config`` file if given, else the configuration
stored in the (first) run file, else the defaults; then ``--set``, ``--band``,
``--start`` and ``--sensor``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ridgedyn.apps.spectrum_report import (compare_runs, load_run_signal, analyze_signal, ridge_frequency, stored_config,
                                           write_spectrum_outputs)
from ridgedyn.config import PRESETS, Config, load_config, parse_overrides


def _add_common(p) -> None:
    p.add_argument("--signal", default="pressure", metavar="NAME",
                   help="variable to analyse: pressure (default), friction_force, normal_force, base_sensor_pressure, ...")
    p.add_argument("--index", action="append", default=[], metavar="DIM=I",
                   help="pick one entry of an extra dimension (e.g. --index probe=0), repeatable")
    p.add_argument("--band", nargs=2, type=float, default=None, metavar=("LOW", "HIGH"),
                   help="band of interest in Hz (default spectrum.band_low/high: 60 500, Pacinian)")
    p.add_argument("--start", type=float, default=None, metavar="S", help="analyse from this time on (s)")
    p.add_argument("--sensor", default=None, choices=("none", "biotac"), help="apply the BioTac-like channel first")
    p.add_argument("--config", default=None, metavar="CONFIG", help="TOML configuration for the [spectrum] settings")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="override one key (repeatable)")
    p.add_argument("--preset", default=None, choices=sorted(PRESETS), help="start from a named preset")
    p.add_argument("-o", "--output", default="results", metavar="DIR", help="output folder (default: results)")


def register(sub) -> None:
    p = sub.add_parser("spectrum", help="PSD, peaks, band powers and spectrogram of one signal of a run file")
    p.add_argument("run_file", metavar="RUN", help="netCDF file with a 'time' coordinate, or a CSV of time,value")
    _add_common(p)
    p.add_argument("--lines", action="store_true",
                   help="trace each strong line to the texture, the ridges or a held-contact mode of the skin on its "
                        "core (needs a dynamic run file with its configuration; written to spectrum.json)")
    p.set_defaults(func=run)
    q = sub.add_parser("compare", help="overlay the spectra of several run files and tabulate band powers")
    q.add_argument("run_files", nargs="+", metavar="RUN", help="two or more netCDF run files (or CSVs)")
    _add_common(q)
    q.set_defaults(func=run_compare)


def _parse_index(items) -> dict[str, int]:
    from ridgedyn.errors import UsageError

    out = {}
    for it in items:
        dim, sep, val = it.partition("=")
        try:
            out[dim.strip()] = int(val)
        except ValueError:
            raise UsageError(f"--index expects DIM=INTEGER, got {it!r}") from None
        if not sep or not dim.strip():
            raise UsageError(f"--index expects DIM=INTEGER, got {it!r}")
    return out


def _resolve_config(args, ds) -> Config:
    overrides = parse_overrides(list(args.set))
    if args.band is not None:
        overrides["spectrum.band_low"], overrides["spectrum.band_high"] = args.band
    if args.start is not None:
        overrides["spectrum.start_time"] = args.start
    if args.sensor is not None:
        overrides["spectrum.sensor"] = args.sensor
    if args.config is not None or args.preset is not None:
        return load_config(args.config, overrides=overrides, preset=args.preset)
    base = stored_config(ds)
    return (base or Config()).replace(**overrides) if overrides else (base or Config())


def run(args) -> int:
    from ridgedyn.files import ensure_output_dir

    select = _parse_index(args.index)
    sig, ds = load_run_signal(args.run_file, args.signal, select)
    cfg = _resolve_config(args, ds)
    out = ensure_output_dir(args.output)
    rf = ridge_frequency(stored_config(ds)) if ds is not None else None
    res = analyze_signal(sig, cfg, rf, ds)
    report = None
    if args.lines:
        report = _line_report(ds, cfg, res)
        res.update(report)
    res = write_spectrum_outputs(sig, res, out, cfg, rf, res.get("held_contact_modes"))
    u = res["units"]["power"]
    print(f"{sig.name}: {res['n_samples']} samples at {res['fs']:g} Hz, df = {res['df']:.3g} Hz ({res['engine']} FFT)")
    print(f"peak {res['peak_frequency']:.1f} Hz; band {res['band'][0]:g}-{res['band'][1]:g} Hz power "
          f"{res['band_power']:.4g} {u} = {100 * res['band_fraction']:.2f} % of {res['total_power']:.4g} {u}; "
          f"centroid {res['spectral_centroid']:.1f} Hz")
    names = ["spectrum.csv", "spectrum.json"] + (["spectrum.png", "spectrogram.png"] if cfg.output.figures else [])
    if report is not None:
        from ridgedyn.apps.line_report import format_lines

        modes = ", ".join(f"{x:.0f}" for x in report["held_contact_modes"][:3])
        print(f"held-contact modes ({report['held_nodes']} nodes held, {report['hold']}): {modes} Hz; lines:")
        for line in format_lines(report, sig.unit if sig.unit not in ("?", "") else "unit"):
            print("  " + line)
    print("wrote " + ", ".join(str(out / n) for n in names if (out / n).is_file()))
    return 0


def _line_report(ds, cfg: Config, res: dict) -> dict:
    """:func:`ridgedyn.apps.line_report.explain_run_spectrum` of a run file, refusing what it cannot explain."""
    from ridgedyn.apps.line_report import explain_run_spectrum
    from ridgedyn.errors import UsageError

    run_cfg = stored_config(ds) if ds is not None else None
    if run_cfg is None or "contact_state" not in ds.data_vars:
        raise UsageError("--lines needs a dynamic run file (netCDF) that records its configuration and contact_state")
    try:
        return explain_run_spectrum(ds, run_cfg.replace(**{"spectrum.start_time": cfg.spectrum.start_time}), res)
    except ValueError as exc:
        raise UsageError(f"--lines: {exc}") from None


def run_compare(args) -> int:
    from ridgedyn.errors import UsageError
    from ridgedyn.files import ensure_output_dir, write_csv, write_json
    from ridgedyn.results.io import save_figure

    if len(args.run_files) < 2:
        raise UsageError("compare needs at least two run files")
    select = _parse_index(args.index)
    first = args.run_files[0]
    ds0 = None if Path(first).suffix.lower() in (".csv", ".txt") else load_run_signal(first, args.signal, select)[1]
    cfg = _resolve_config(args, ds0)
    out = ensure_output_dir(args.output)
    rows = compare_runs(args.run_files, args.signal, cfg, select)
    labels = [r["label"] for r in rows]
    if len(set(labels)) < len(labels):
        labels = [f"{i}:{lab}" for i, lab in enumerate(labels)]
    ref = rows[0]["band_power"]
    nan = float("nan")
    write_csv(out / "compare.csv", {
        "run": np.arange(len(rows)),
        "band_power": [r["band_power"] for r in rows],
        "total_power": [r["total_power"] for r in rows],
        "band_fraction": [r["band_fraction"] for r in rows],
        "band_power_ratio_to_run0": [r["band_power"] / ref if ref > 0 else nan for r in rows],
        "peak_frequency_Hz": [r["peak_frequency"] for r in rows],
        "spectral_centroid_Hz": [r["spectral_centroid"] for r in rows],
        "mean_normal_force_N": [r["mean_normal_force"] if r["mean_normal_force"] is not None else nan for r in rows],
        "band_power_per_fn2": [r["band_power_per_fn2"] if r["band_power_per_fn2"] is not None else nan for r in rows],
    }, header_note="runs: " + "; ".join(f"{i}={r['source']}" for i, r in enumerate(rows)) +
       f"\npowers in {rows[0]['units']['power']}, per_fn2 in {rows[0]['units']['power']}/N^2")
    curves = {lab: (r.pop("frequency"), r.pop("psd")) for lab, r in zip(labels, rows)}
    write_json(out / "compare.json", {"signal": args.signal, "runs": dict(zip(labels, rows))}, cfg)
    if cfg.output.figures:
        from ridgedyn.apps.plots.spectrum import plot_compare

        rfs = {f"v/ridge_period ({lab})": r["ridge_frequency"] for lab, r in zip(labels, rows) if r.get("ridge_frequency")}
        marks = {k: v for k, v in rfs.items() if v not in list(rfs.values())[:list(rfs).index(k)]}
        save_figure(plot_compare(curves, rows[0]["band"], unit=rows[0]["units"]["signal"],
                                 title=f"{args.signal}: band power ratio to {labels[0]}: " +
                                 ", ".join(f"{r['band_power'] / ref:.3g}" for r in rows[1:]) if ref > 0 else args.signal,
                                 marks=marks), out / "compare.png")
    u = rows[0]["units"]["power"]
    print(f"{'run':<24} {'band power (' + u + ')':>18} {'fraction':>9} {'peak Hz':>9} {'/Fn^2':>12} {'ratio':>8}")
    for lab, r in zip(labels, rows):
        pf = r["band_power_per_fn2"]
        print(f"{lab[:24]:<24} {r['band_power']:>18.4g} {r['band_fraction']:>9.4f} {r['peak_frequency']:>9.1f} "
              f"{(f'{pf:.4g}' if pf is not None else 'n/a'):>12} {(r['band_power'] / ref if ref > 0 else nan):>8.3g}")
    print(f"wrote {out / 'compare.csv'}, {out / 'compare.json'}" + (f", {out / 'compare.png'}" if cfg.output.figures else ""))
    return 0
