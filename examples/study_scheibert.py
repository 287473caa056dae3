"""Study 4: Scheibert et al. (Science 2009) in silico: does ridged skin concentrate the spectrum at v/ridge_period?

Uses the runs of study 1 (same configurations, same run cache; they are
simulated here if study 1 has not run). For the finest smooth and ridged
meshes and each virtual sensor it reports the fraction of the vibration power
within +-10 % of v/ridge_period and of its 2nd and 3rd harmonics, the line
contrast, and the ridged/smooth ratio of the power around v/ridge_period
(normalised by the mean normal force squared) -- the quantity Scheibert et al.
found amplified by up to ~100x (REFERENCES.md; their sensor details are
unverified). The smooth-skin value is only meaningful if study 1 showed it
mesh-converged; this script repeats that check on the line power.

Run: ``python examples/study_scheibert.py [same options as study_smooth_vs_ridged.py]``.
"""
from __future__ import annotations

from pathlib import Path

from study_common import (finish, line_power, make_config, markdown_table, parser, ridge_frequency, save_figure,
                          simulate, spectrum_of)
from study_smooth_vs_ridged import SIGNALS, cases


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/scheibert")
    p.add_argument("--levels", type=int, default=3)
    p.add_argument("--ridged-levels", type=int, default=2)
    p.add_argument("--velocity", type=float, default=0.1)
    p.add_argument("--n-ridges", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir
    from ridgedyn.apps.plots.spectrum import plot_compare

    out = ensure_output_dir(args.output)
    analysed = args.duration or (0.006 if args.tiny else 0.05)
    runs = {}
    for skin, level, ov in cases(args):
        if args.tiny:
            ov = {**ov, "geometry.n_ridges": 3, "loading.normal_force": 0.6 * 3 / 20}
        cfg = make_config(ov, args.set, tiny=args.tiny, preset=args.preset, analysed=analysed)
        ds, _ = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
        runs[(skin, level)] = (cfg, ds)
    rows, data, notes = [], {}, []
    for name in SIGNALS:
        per = {}
        for (skin, level), (cfg, ds) in runs.items():
            if name not in ds:
                continue
            r = spectrum_of(ds, cfg, name)
            fr = ridge_frequency(cfg)
            lines = [line_power(r, k * fr) for k in (1, 2, 3)]
            per[(skin, level)] = (r, fr, lines)
        sm = sorted(k for k in per if k[0] == "smooth")
        rd = sorted(k for k in per if k[0] == "ridged")
        if not sm or not rd:
            continue
        line_levels = [per[k][2][0] for k in sm]
        changes = [abs(line_levels[i] - line_levels[i - 1]) / abs(line_levels[i]) for i in range(1, len(sm))]
        conv = len(changes) >= 2 and all(c <= 0.10 for c in changes[-2:])
        rs, fr, ls = per[sm[-1]]
        rr, _, lr = per[rd[-1]]
        fn_s, fn_r = rs["mean_normal_force"], rr["mean_normal_force"]
        amp = (lr[0] / fn_r ** 2) / (ls[0] / fn_s ** 2)
        for key, (r, _, lines) in ((sm[-1], per[sm[-1]]), (rd[-1], per[rd[-1]])):
            tot = r["total_power"]
            h = r.get("ridge_harmonics") or []
            rows.append([name, key[0], key[1], fr, lines[0] / tot, sum(x for x in lines if x == x) / tot,
                         h[0]["contrast"] if h else float("nan"), r["peak_frequency"], r["band_fraction"]])
        unit = rr["units"]["power"]
        notes.append(f"{name}: ridged/smooth power around v/ridge_period = {fr:.0f} Hz (per Fn^2): {amp:.3g}x "
                     f"(Scheibert et al.: up to ~100x). Smooth-skin line power over the mesh levels: " +
                     ", ".join(f"{x:.3g}" for x in line_levels) + f" {unit}, changes " +
                     ", ".join(f"{100 * c:.1f} %" for c in changes) +
                     (" (converged within 10 %)" if conv else " (NOT converged within 10 %: the ratio is indicative only)"))
        data[name] = {"amplification_at_ridge_frequency": amp, "smooth_line_power_levels": line_levels,
                      "smooth_line_converged": conv, "ridge_frequency": fr,
                      "ridged_line_fraction": lr[0] / rr["total_power"], "smooth_line_fraction": ls[0] / rs["total_power"]}
        save_figure(plot_compare({"smooth (finest mesh)": (rs["frequency"], rs["psd"]),
                                  "ridged (finest mesh)": (rr["frequency"], rr["psd"])}, rr["band"],
                                 unit=rr["units"]["signal"], title=f"{name}: Scheibert et al. 2009 in silico",
                                 marks={f"v/ridge_period = {fr:.0f} Hz": fr, f"2 v/ridge_period": 2 * fr}),
                    out / f"scheibert_{name}.png")
    table = markdown_table(["signal", "skin", "level", "v/w (Hz)", "fraction of power at v/w",
                            "fraction at v/w, 2v/w, 3v/w", "contrast at v/w", "peak (Hz)", "fraction in 60-500 Hz"], rows)
    if args.tiny:
        notes.append("TINY pipeline test: these numbers are not results.")
    finish(out, "scheibert", table, data, notes="\n\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
