"""Study 5: quasi-static vs dynamic slip frequency; what does damping do to it?

The thesis predicted, from its quasi-static cascade (slip wavelength ~2.8 um on a
flat surface, mu = 0.2, 2 um indentation), a slip frequency of
20 mm/s / 2.8 um ~ 7.1 kHz. Here the same configuration (thesis geometry,
displacement loading, flat rigid surface, 20 mm/s) is run

* quasi-statically (``quasistatic.results.run``; its steady slip wavelength gives
  v / lambda), if that package is importable, and
* dynamically (``ridgedyn.solvers.run.run_dynamic``) for several Rayleigh damping
  ratios, sampled at ``--sample-rate`` (default 100 kHz, Nyquist 50 kHz).

For the dynamic runs the friction force and the pressure proxy are analysed in
the band ``--band`` (default 1-40 kHz): strongest line, its harmonics, the
spectral centroid, and the power near the quasi-static prediction. The slip
events are also counted directly: every stick-to-slip transition of a contact
node in the recorded ``contact_state`` (time, contact) during steady sliding;
their mean rate per node is the dynamic slip frequency and v / rate the
dynamic slip wavelength (transitions closer than one sample period are
merged, so rates near the sample rate are underestimated).

Run: ``python examples/study_quasistatic_vs_dynamic.py [-o DIR] [--damping 0 0.05 0.2] [--tiny]``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from study_common import finish, line_power, make_config, markdown_table, parser, save_figure, simulate, spectrum_of

THESIS_LAMBDA = 2.8e-6  # m, the thesis's slip wavelength at mu = 0.2, 2 um (REFERENCES.md)


def quasistatic_wavelength(cfg) -> tuple[float, str]:
    """(slip wavelength m, source) from the quasi-static package, else the thesis value."""
    try:
        from quasistatic import metrics
        from quasistatic.results import run

        ds = run(cfg)
        slipped = np.asarray(ds["slipped"].values)
        travel = np.asarray(ds["surface_travel"].values)
        ev = metrics.slip_events(slipped, travel)
        wl = metrics.slip_wavelength(ev, slipped.shape[1], float(travel[-1] - travel[0]))
        if np.isfinite(wl.value) and wl.value > 0:
            return float(wl.value), f"quasistatic solver ({wl.count} steady intervals, spread {wl.spread * 1e6:.2f} um)"
    except Exception as exc:  # the package is developed concurrently; fall back openly
        return THESIS_LAMBDA, f"thesis value (quasi-static solver unavailable: {type(exc).__name__}: {exc})"
    return THESIS_LAMBDA, "thesis value (quasi-static run gave no steady wavelength)"


def slip_statistics(ds, cfg) -> dict:
    """Stick-to-slip events per contact node in the steady window: rate (Hz), wavelength (m), time fractions."""
    if "contact_state" not in ds:
        return {"rate": float("nan"), "wavelength": float("nan"), "slip_fraction": float("nan"),
                "stick_fraction": float("nan")}
    t = np.asarray(ds["time"].values, dtype=float)
    st = np.asarray(ds["contact_state"].values)[t >= cfg.spectrum.start_time]
    dur = st.shape[0] * (t[1] - t[0])
    slip = st == 2
    onsets = np.sum(slip[1:] & ~slip[:-1], axis=0)  # (contact,)
    touching = np.any(st != 0, axis=0)
    rate = float(np.mean(onsets[touching]) / dur) if np.any(touching) else float("nan")
    return {"rate": rate, "wavelength": cfg.scan.velocity / rate if rate > 0 else float("inf"),
            "slip_fraction": float(np.mean(slip[:, touching])), "stick_fraction": float(np.mean(st[:, touching] == 1)),
            "events_per_node": onsets.tolist()}


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/quasistatic_vs_dynamic")
    p.add_argument("--damping", type=float, nargs="+", default=[0.0, 0.05, 0.2], help="Rayleigh damping ratios")
    p.add_argument("--velocity", type=float, default=0.02, help="m/s (thesis: 20 mm/s)")
    p.add_argument("--sample-rate", type=float, default=100e3, help="Hz")
    p.add_argument("--band", type=float, nargs=2, default=[1000.0, 40000.0], help="Hz")
    p.add_argument("--n-ridges", type=int, default=20)
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir
    from ridgedyn.apps.plots.spectrum import plot_compare

    out = ensure_output_dir(args.output)
    n = 3 if args.tiny else args.n_ridges
    base = {"geometry.n_ridges": n, "scan.velocity": args.velocity, "surface.kind": "flat",
            "loading.mode": "displacement", "loading.indentation": 2e-6,
            "friction.mu_static": 0.2, "friction.mu_kinetic": 0.2, "dynamic.sample_rate": args.sample_rate}
    band = tuple(args.band) if not args.tiny else (1000.0, min(args.band[1], args.sample_rate / 2))
    qs_cfg = make_config(base, args.set, tiny=args.tiny, preset=args.preset)
    lam, lam_src = quasistatic_wavelength(qs_cfg.replace(**{"quasistatic.iterations": 60}) if args.tiny else qs_cfg)
    f_qs = args.velocity / lam
    analysed = args.duration or (0.004 if args.tiny else 0.02)
    rows, data, curves = [], {"quasistatic": {"wavelength": lam, "source": lam_src, "frequency": f_qs},
                              "thesis_frequency": args.velocity / THESIS_LAMBDA, "runs": []}, {}
    slip_rows = []
    for zeta in args.damping:
        cfg = make_config({**base, "dynamic.damping_ratio": zeta}, args.set, tiny=args.tiny, preset=args.preset, analysed=analysed)
        ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
        for name in ("friction_force", "pressure"):
            if name not in ds:
                continue
            r = spectrum_of(ds, cfg, name, band=band, ridge_f=f_qs)
            near = line_power(r, f_qs)
            h = r.get("harmonics") or []
            rows.append([zeta, name, r["peak_frequency"], (args.velocity / r["peak_frequency"] * 1e6 if r["peak_frequency"] > 0 else float("nan")),
                         ", ".join(f"{e['frequency']:.0f}" for e in h[1:4]), r["band_centroid"], near / r["total_power"],
                         r["band_fraction"], r["rms"]])
            if name == "friction_force":
                curves[f"damping ratio {zeta:g}"] = (r["frequency"], r["psd"])
            data["runs"].append({"damping_ratio": zeta, "signal": name, "peak_frequency": r["peak_frequency"],
                                 "band_centroid": r["band_centroid"], "power_near_quasistatic": near,
                                 "harmonics": h, "wall_s": wall, "config_hash": cfg.hash(),
                                 "total_power": r["total_power"], "band_power": r["band_power"], "rms": r["rms"]})
        ss = slip_statistics(ds, cfg)
        data["runs"].append({"damping_ratio": zeta, "signal": "contact_state", "slip": ss})
        slip_rows.append([zeta, ss["rate"], ss["wavelength"] * 1e6, ss["slip_fraction"], ss["stick_fraction"]])
        print(f"damping {zeta:g}: done ({'cached' if wall is None else f'{wall:.0f} s'}); slip rate per node "
              f"{ss['rate']:.4g} Hz", flush=True)
    table = markdown_table(["damping ratio", "signal", "strongest line (Hz)", "v / line (um)", "next harmonics (Hz)",
                            f"centroid {band[0]:g}-{band[1]:g} Hz (Hz)", "fraction near v/lambda_qs",
                            f"fraction in {band[0]:g}-{band[1]:g} Hz", "rms (SI)"], rows)
    table += "\n\nSlip events counted in contact_state (steady window):\n\n" + markdown_table(
        ["damping ratio", "stick-to-slip events per node per s (Hz)", "v / rate (um)", "time fraction slipping",
         "time fraction sticking"], slip_rows)
    notes = [f"quasi-static slip wavelength {lam * 1e6:.3g} um ({lam_src}) -> v/lambda = {f_qs:.4g} Hz; "
             f"thesis estimate {args.velocity / THESIS_LAMBDA:.4g} Hz."]
    if args.tiny:
        notes.append("TINY pipeline test: these numbers are not results.")
    if curves:
        save_figure(plot_compare(curves, band, unit="N", title="friction force: dynamic model vs damping",
                                 marks={f"quasi-static v/lambda = {f_qs:.0f} Hz": f_qs}), out / "spectra.png")
    finish(out, "quasistatic_vs_dynamic", table, data, notes="\n\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
