"""Study 1: smooth vs ridged skin on the same random rough surface at the same mean normal force.

Question: by how much do ridges change the vibration power in the Pacinian band
(60-500 Hz) and around the ridge frequency v/ridge_period?

Numerical trap handled here: with node-based contact a smooth skin whose top
surface is meshed at node spacing h behaves like a ridged skin of period h (and
2h, P2 vertex/mid-node masses alternate) and puts spurious lines at v/h and
v/2h into its spectrum. The smooth skin is therefore run on ``--levels``
successively halved meshes, the change of its band power between successive
levels is printed, and the smooth/ridged ratio is quoted only if the last two
changes are both within 10 %. The power around v/h and v/2h is tabulated to
show the spurious lines moving with the mesh.

Signals: the global fluid-pressure proxy (``pressure``) and the local base
sensor (``base_sensor_pressure``, normal traction on a patch of the base).

Run: ``python examples/study_smooth_vs_ridged.py [-o DIR] [--duration S] [--levels 3] [--tiny]``.
"""
from __future__ import annotations

import math
from pathlib import Path

from study_common import (INCH, finish, line_power, make_config, markdown_table, parser, ridge_frequency,
                          save_figure, simulate, spectrum_of, strip_arrays)

SIGNALS = ("pressure", "base_sensor_pressure")


def common_overrides(args) -> dict:
    n = args.n_ridges
    return {
        "geometry.n_ridges": n,
        "scan.velocity": args.velocity,
        "surface.kind": "random", "surface.rms": 0.5e-6, "surface.hurst": 0.8,
        "surface.lambda_min": 50e-6, "surface.lambda_max": 2e-3, "surface.seed": args.seed,
        "loading.mode": "force",
        # same load per ridge as the thesis calibration (0.59 N over 20 ridges)
        "loading.normal_force": 0.6 * n / 20,
    }


def cases(args):
    base = common_overrides(args)
    out = []
    for k in range(args.levels):
        size = INCH / 256 / 2 ** k
        out.append(("smooth", k, {**base, "geometry.ridge_profile": "flat", "contact.nodes": "surface",
                                  "mesh.size": size}))
    for k in range(args.ridged_levels):
        size = INCH / 256 / 2 ** k
        out.append(("ridged", k, {**base, "mesh.size": size}))
    return out


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/smooth_vs_ridged")
    p.add_argument("--levels", type=int, default=3, help="smooth-skin mesh levels (each halves h)")
    p.add_argument("--ridged-levels", type=int, default=2, help="ridged-skin mesh levels")
    p.add_argument("--velocity", type=float, default=0.1, help="scan speed, m/s (0.1: v/ridge_period = 252 Hz)")
    p.add_argument("--n-ridges", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir

    out = ensure_output_dir(args.output)
    analysed = args.duration or (0.006 if args.tiny else 0.05)
    results = []
    for skin, level, ov in cases(args):
        if args.tiny:
            ov = {**ov, "geometry.n_ridges": 3, "loading.normal_force": 0.6 * 3 / 20}
        cfg = make_config(ov, args.set, tiny=args.tiny, preset=args.preset, analysed=analysed)
        ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
        from ridgedyn.fem.model import build_model

        model = build_model(cfg)
        import numpy as np

        h_node = float(np.median(np.diff(model.top_x)))
        fr = ridge_frequency(cfg)
        row = {"skin": skin, "level": level, "mesh_size": cfg.mesh.size, "h_node": h_node, "dofs": int(model.fe.ndof),
               "wall_s": wall, "ridge_frequency": fr, "config_hash": cfg.hash(), "signals": {}}
        for name in SIGNALS:
            if name not in ds:
                continue
            r = spectrum_of(ds, cfg, name)
            v = cfg.scan.velocity
            r["spurious_v_over_h"] = line_power(r, v / h_node)
            r["spurious_v_over_2h"] = line_power(r, v / (2 * h_node))
            r["ridge_line"] = line_power(r, fr)
            row["signals"][name] = r
        results.append(row)
        print(f"{skin} level {level}: {row['dofs']} dofs, h_node {h_node * 1e6:.1f} um, "
              f"wall {'cached' if wall is None else f'{wall:.0f} s'}", flush=True)

    # --- smooth-skin convergence, then ratios -------------------------------------------------
    tables, data, notes = [], {"runs": []}, []
    for name in SIGNALS:
        sm = [r for r in results if r["skin"] == "smooth" and name in r["signals"]]
        rd = [r for r in results if r["skin"] == "ridged" and name in r["signals"]]
        if not sm or not rd:
            continue
        unit = sm[0]["signals"][name]["units"]["power"]
        rows = []
        for r in sm + rd:
            s = r["signals"][name]
            rows.append([r["skin"], r["level"], f"{r['h_node'] * 1e6:.1f}", r["dofs"], s["band_power"],
                         s["ridge_line"], s["spurious_v_over_2h"], s["spurious_v_over_h"], s["peak_frequency"],
                         s["mean_normal_force"], s["band_power"] / s["mean_normal_force"] ** 2])
        tables.append(f"### {name}\n\n" + markdown_table(
            ["skin", "level", "node spacing (um)", "dofs", f"band power 60-500 Hz ({unit})",
             f"power at v/w +-10% ({unit})", f"power at v/2h ({unit})", f"power at v/h ({unit})",
             "peak (Hz)", "mean Fn (N)", f"band power / Fn^2 ({unit}/N^2)"], rows))
        bp = [r["signals"][name]["band_power"] for r in sm]
        changes = [abs(bp[k] - bp[k - 1]) / abs(bp[k]) for k in range(1, len(bp))]
        converged = len(changes) >= 2 and all(c <= 0.10 for c in changes[-2:])
        msg = (f"{name}: smooth-skin band power over the levels: " + ", ".join(f"{b:.4g}" for b in bp) +
               f" {unit}; relative changes " + ", ".join(f"{100 * c:.1f} %" for c in changes) +
               (" -> converged (within 10 % over two refinements)" if converged else
                " -> NOT converged within 10 % over two refinements: no smooth/ridged ratio is quoted"))
        rbp = [r["signals"][name]["band_power"] for r in rd]
        if len(rbp) > 1:
            msg += ("; ridged-skin band power over its levels: " + ", ".join(f"{b:.4g}" for b in rbp) +
                    " (changes " + ", ".join(f"{100 * abs(rbp[k] - rbp[k - 1]) / abs(rbp[k]):.1f} %"
                                             for k in range(1, len(rbp))) + ")")
        ratio = ratio_line = None
        if converged:
            s_ref, r_ref = sm[-1]["signals"][name], rd[-1]["signals"][name]
            fn_s, fn_r = s_ref["mean_normal_force"], r_ref["mean_normal_force"]
            ratio = (r_ref["band_power"] / fn_r ** 2) / (s_ref["band_power"] / fn_s ** 2)
            ratio_line = (r_ref["ridge_line"] / fn_r ** 2) / (s_ref["ridge_line"] / fn_s ** 2)
            msg += (f"; ridged/smooth (finest meshes, per Fn^2) band power ratio {ratio:.3g}, "
                    f"ratio around v/ridge_period {ratio_line:.3g}")
        notes.append(msg)
        data[name] = {"smooth_band_power": bp, "relative_changes": changes, "converged": converged,
                      "ratio_band": ratio, "ratio_ridge_line": ratio_line}
        from ridgedyn.apps.plots.spectrum import plot_compare

        curves = {f"{r['skin']} h={r['h_node'] * 1e6:.0f} um": (r["signals"][name]["frequency"],
                                                                 r["signals"][name]["psd"]) for r in sm + rd}
        fr = sm[0]["ridge_frequency"]
        save_figure(plot_compare(curves, sm[0]["signals"][name]["band"], unit=sm[0]["signals"][name]["units"]["signal"],
                                 title=f"{name}: smooth vs ridged skin, random surface",
                                 marks={f"v/ridge_period = {fr:.0f} Hz": fr}), out / f"spectra_{name}.png")
    for r in results:
        data["runs"].append({**{k: v for k, v in r.items() if k != "signals"},
                             "signals": {k: strip_arrays(v) for k, v in r["signals"].items()}})
    if args.tiny:
        notes.append("TINY pipeline test: these numbers are not results.")
    finish(out, "smooth_vs_ridged", "\n\n".join(tables), data, notes="\n\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
