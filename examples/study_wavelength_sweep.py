"""Study 2: texture-wavelength sweep on sinusoidal gratings: does the response peak follow v / Lambda?

For each grating wavelength Lambda the ridged skin slides at speed v at a fixed
mean normal force; the spectrum of each signal (pressure proxy, base sensor,
friction force) is searched for the line nearest v / Lambda (within +-max(3 %, 2.5 df)) and its harmonics. The table
gives the measured line frequency, its contrast over the neighbouring PSD
(>> 1: a line), the strongest peak overall, and the least-squares slope of
measured vs expected frequency (1 if the peak follows v / Lambda).

Run: ``python examples/study_wavelength_sweep.py [-o DIR] [--wavelengths 0.25e-3 0.5e-3 1e-3 2e-3] [--tiny]``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from study_common import (finish, make_config, markdown_table, parser, save_figure, simulate, spectrum_of,
                          strip_arrays)


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/wavelength_sweep")
    p.add_argument("--wavelengths", type=float, nargs="+", default=[0.25e-3, 0.5e-3, 1e-3, 2e-3], help="m")
    p.add_argument("--amplitude", type=float, default=1e-6, help="grating amplitude, m")
    p.add_argument("--velocity", type=float, default=0.1, help="m/s")
    p.add_argument("--n-ridges", type=int, default=8)
    p.add_argument("--signals", nargs="+", default=["pressure", "base_sensor_pressure", "friction_force"])
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir
    from ridgedyn.apps.plots.spectrum import plot_compare

    out = ensure_output_dir(args.output)
    analysed = args.duration or (0.006 if args.tiny else 0.05)
    n = 3 if args.tiny else args.n_ridges
    rows, data, curves = [], {"runs": []}, {}
    expected, measured = {}, {}
    from ridgedyn.analysis.spectra import harmonics

    for lam in args.wavelengths:
        ov = {"geometry.n_ridges": n, "scan.velocity": args.velocity, "surface.kind": "sine",
              "surface.wavelength": lam, "surface.amplitude": args.amplitude,
              "loading.mode": "force", "loading.normal_force": 0.6 * n / 20}
        cfg = make_config(ov, args.set, tiny=args.tiny, preset=args.preset, analysed=analysed)
        ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
        f_exp = args.velocity / lam
        for name in args.signals:
            if name not in ds:
                continue
            r = spectrum_of(ds, cfg, name)
            f, P, df = r["frequency"], r["psd"], r["df"]
            h = harmonics(f, P, f_exp, n_max=4, rel_tol=0.03) if f_exp < f[-1] else []
            line = h[0] if h else None
            nan = float("nan")
            rows.append([f"{lam * 1e3:g}", name, f_exp, line["frequency"] if line else nan,
                         line["contrast"] if line else nan, line["power"] / r["total_power"] if line else nan,
                         r["peak_frequency"], r["band_power"], df,
                         ", ".join(f"{e['order']}:{e['contrast']:.3g}" for e in h[1:]),
                         "yes" if line and line["is_peak"] else "no"])
            if line and line["contrast"] > 3 and line["is_peak"]:
                expected.setdefault(name, []).append(f_exp)
                measured.setdefault(name, []).append(line["frequency"])
            if name == args.signals[0]:
                curves[f"Lambda = {lam * 1e3:g} mm"] = (f, P)
            data["runs"].append({"wavelength": lam, "signal": name, "expected_frequency": f_exp, "harmonics": h,
                                 "wall_s": wall, "config_hash": cfg.hash(), "spectrum": strip_arrays(r)})
            print(f"Lambda {lam * 1e3:g} mm, {name}: expected {f_exp:.1f} Hz, line at "
                  f"{line['frequency'] if line else nan:.1f} Hz, contrast {line['contrast'] if line else nan:.3g}",
                  flush=True)
    table = markdown_table(["Lambda (mm)", "signal", "v/Lambda (Hz)", "line found (Hz)", "contrast",
                            "fraction of power in the line", "strongest peak (Hz)", "band power 60-500 Hz (signal unit^2)",
                            "df (Hz)", "harmonic contrasts (order:contrast)", "local maximum"], rows)
    notes = ["contrast = PSD maximum within +-max(3 %, 2.5 df) of v/Lambda over the median PSD of the "
             "neighbouring +-5 windows (~1: no line; band power in the unit of the signal squared)."]
    data["slope"] = {}
    for name in args.signals:
        e, m = np.array(expected.get(name, [])), np.array(measured.get(name, []))
        if e.size >= 2:
            slope = float(np.sum(e * m) / np.sum(e * e))
            notes.append(f"{name}: measured line frequency = {slope:.4f} x v/Lambda (least squares through 0, "
                         f"{e.size} of {len(args.wavelengths)} gratings with a local-maximum line of contrast > 3); max deviation "
                         f"{np.max(np.abs(m - e)):.2g} Hz (df = {rows[0][8]:.3g} Hz)")
            data["slope"][name] = slope
        else:
            notes.append(f"{name}: {e.size} of {len(args.wavelengths)} gratings gave a local-maximum line with contrast > 3: "
                         "no slope fitted")
    if args.tiny:
        notes.append("TINY pipeline test: these numbers are not results.")
    if curves:
        save_figure(plot_compare(curves, (60.0, 500.0), unit="Pa", title=f"{args.signals[0]}: sinusoidal gratings at "
                                 f"v = {args.velocity * 1e3:g} mm/s"), out / "spectra.png")
    finish(out, "wavelength_sweep", table, data, notes="\n\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
