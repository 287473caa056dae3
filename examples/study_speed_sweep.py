"""Study 3: speed sweep 10-200 mm/s: where does the ridge frequency v/ridge_period fall relative to the Pacinian band?

Ridged skin on the random rough surface of study 1, fixed mean normal force.
Each run is long enough for ``--periods`` ridge periods of steady sliding
(at least ``--duration``). Reported per speed: v/ridge_period and whether it lies
in 60-500 Hz, the power around it (+-10 %) and its contrast over the
neighbouring PSD, the band power, the Pacinian-weighted power (with the bounds
from the threshold curve's stated uncertainty), the spectral centroid and the
band power seen through the BioTac-like channel.

Run: ``python examples/study_speed_sweep.py [-o DIR] [--speeds 0.01 0.02 0.05 0.1 0.2] [--tiny]``.
"""
from __future__ import annotations

from pathlib import Path

from study_common import (finish, line_power, make_config, markdown_table, parser, ridge_frequency, save_figure,
                          simulate, spectrum_of, strip_arrays)


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/speed_sweep")
    p.add_argument("--speeds", type=float, nargs="+", default=[0.01, 0.02, 0.05, 0.1, 0.2], help="m/s")
    p.add_argument("--periods", type=float, default=6.0, help="ridge periods of steady sliding per run")
    p.add_argument("--n-ridges", type=int, default=8)
    p.add_argument("--signals", nargs="+", default=["pressure", "base_sensor_pressure"])
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir
    from ridgedyn.apps.plots.spectrum import plot_compare
    from ridgedyn.analysis.spectra import analyze

    out = ensure_output_dir(args.output)
    n = 3 if args.tiny else args.n_ridges
    rows, data, curves = [], {"runs": []}, {}
    for v in args.speeds:
        ov = {"geometry.n_ridges": n, "scan.velocity": v, "surface.kind": "random", "surface.rms": 0.5e-6,
              "surface.hurst": 0.8, "surface.lambda_min": 50e-6, "surface.lambda_max": 2e-3, "surface.seed": 0,
              "loading.mode": "force", "loading.normal_force": 0.6 * n / 20}
        probe = make_config(ov, args.set, tiny=args.tiny, preset=args.preset)
        analysed = max(args.duration or 0.05, args.periods * probe.geometry.ridge_period / v)
        if args.tiny:
            analysed = args.duration or 0.006
        cfg = make_config(ov, args.set, tiny=args.tiny, preset=args.preset, analysed=analysed)
        ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
        fr = ridge_frequency(cfg)
        fs = (ds["time"].size - 1) / float(ds["time"][-1] - ds["time"][0])
        for name in args.signals:
            if name not in ds:
                continue
            r = spectrum_of(ds, cfg, name)
            line = line_power(r, fr)
            h = r.get("ridge_harmonics") or []
            contrast = h[0]["contrast"] if h else float("nan")
            bt = analyze(ds[name].values, fs, cfg.replace(**{"spectrum.sensor": "biotac"}).spectrum)
            lo, hi = r["pacinian_weighted_power_bounds"]
            rows.append([v * 1e3, name, fr, "yes" if 60 <= fr <= 500 else "no", line, contrast,
                         "yes" if h and h[0]["is_peak"] else "no", r["band_power"], r["pacinian_weighted_power"],
                         f"{lo:.3g}-{hi:.3g}", r["spectral_centroid"], bt["band_power"], r["peak_frequency"], analysed])
            if name == args.signals[0]:
                curves[f"v = {v * 1e3:g} mm/s"] = (r["frequency"], r["psd"])
            data["runs"].append({"velocity": v, "signal": name, "ridge_frequency": fr,
                                 "in_pacinian_band": bool(60 <= fr <= 500), "ridge_line_power": line,
                                 "ridge_contrast": contrast, "wall_s": wall, "config_hash": cfg.hash(),
                                 "spectrum": strip_arrays(r), "biotac_band_power": bt["band_power"]})
            print(f"v {v * 1e3:g} mm/s, {name}: v/w {fr:.1f} Hz, contrast {contrast:.3g}, "
                  f"band power {r['band_power']:.4g}", flush=True)
    unit = "Pa^2"
    table = markdown_table(["v (mm/s)", "signal", "v/ridge_period (Hz)", "in 60-500 Hz", f"power at v/w +-10% ({unit})",
                            "contrast at v/w", "local maximum", f"band power ({unit})", f"Pacinian-weighted ({unit})",
                            "weighted bounds", "centroid (Hz)", f"BioTac band power ({unit})", "peak (Hz)",
                            "analysed (s)"], rows)
    notes = ["contrast = PSD maximum within +-max(3 %, 2.5 df) of v/ridge_period over the median PSD of the "
             "neighbouring +-5 windows (~1: no line)."]
    if args.tiny:
        notes.append("TINY pipeline test: these numbers are not results.")
    if curves:
        save_figure(plot_compare(curves, (60.0, 500.0), unit="Pa", title=f"{args.signals[0]}: speed sweep, ridged skin, "
                                 "random surface"), out / "spectra.png")
    finish(out, "speed_sweep", table, data, notes="\n\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
