"""Fingertip study: ridged against smooth skin on a fine random texture, at the fluid pressure and under the skin.

The fingerprint question on the ``fingertip`` preset: a random texture whose wavelengths all lie below
the ridge period (50-300 um against 397 um) is scanned by ``--n-ridges`` ridges of the fingertip
(rounded crests on the contact band, Prony skin, fluid core, force control; the section carries its
share of the preset's normal force and core mass) and by a smooth skin of the same width (flat top,
the contact band over the whole top). Each pair runs with local Coulomb friction and with the
sub-linear law (``friction.pressure_exponent`` = 0.6, Wandersman et al. 2011), at every contact-band
node spacing of ``--spacings`` (mesh convergence).

Reported per run and signal (the fluid pressure, the vertical stress at a probe under a ridge apex,
and the fluid pressure through the BioTac-like PAC channel): the power around v / ridge period (+-10 %),
in 60-500 Hz, and the mean normal force; then the ridged/smooth ratios per Fn^2 at each spacing, so
that their change under refinement can be read off.

Run: ``python examples/study_fingertip_fingerprint.py [-o DIR] [--spacings ...] [--n-ridges 2]
[--velocity 0.1] [--duration 0.05]`` (docs/studies-fingertip.md).
"""
from __future__ import annotations

from pathlib import Path

from study_common import (finish, line_power, markdown_table, parser, ridge_frequency, save_figure, section_config,
                          simulate, spectrum_of, strip_arrays)

#: the fine texture: every wavelength below the 397 um ridge period
TEXTURE = {"surface.kind": "random", "surface.rms": 0.5e-6, "surface.hurst": 0.8, "surface.lambda_min": 50e-6,
           "surface.lambda_max": 300e-6}

SKINS = {"ridged": {}, "smooth": {"geometry.ridge_profile": "flat", "mesh.contact_band": 0.0}}
LAWS = {"coulomb": 1.0, "sub-linear": 0.6}

#: (label, signal, spectrum.sensor); ``local_syy`` is the vertical stress at the first stress probe,
#: ``dynamic.probe_depth`` under the first ridge's apex (on the fluid core the base sensor's patch of the
#: skin's inner face reads the fluid pressure itself, so it is no local sensor there)
SIGNALS = (("fluid pressure", "pressure", "none"), ("local stress", "local_syy", "none"),
           ("PAC channel", "pressure", "biotac"))


def case_config(skin: str, exponent: float, spacing: float | None, n_ridges: int, v: float, analysed: float,
                extra: list[str] | None = None, preset: str = "fingertip", seed: int = 0):
    """One run: ``skin`` over the fine texture at scan speed ``v`` (m/s), ``n_ridges`` of the section
    (:func:`study_common.section_config`)."""
    ov = {"scan.velocity": v, **TEXTURE, "surface.seed": seed, "friction.pressure_exponent": exponent,
          "dynamic.solver": "modal", **SKINS[skin]}
    if spacing:
        ov["mesh.contact_spacing"] = spacing
    cfg = section_config(ov, n_ridges, analysed, extra, preset)
    return cfg.replace(**{"spectrum.segment_duration": min(analysed, 0.025)})


def measure(ds, cfg) -> dict:
    """Per signal: power at v / ridge period (+-10 %) and in 60-500 Hz, mean Fn; PSD arrays for the figure."""
    fr = ridge_frequency(cfg)
    ds = ds.assign(local_syy=ds["probe_syy"].isel(probe=0))
    out = {}
    for label, name, sensor in SIGNALS:
        c = cfg.replace(**{"spectrum.sensor": sensor})
        r = spectrum_of(ds, c, name, band=(60.0, 500.0), ridge_f=fr)
        out[label] = dict(ridge_line=line_power(r, fr), band=r["band_power"], fn=r["mean_normal_force"],
                          peak=r["peak_frequency"], frequency=r["frequency"], psd=r["psd"])
    return out


def ratios(ridged: dict, smooth: dict) -> dict:
    """Ridged/smooth per Fn^2 of the line at v / ridge period and of the 60-500 Hz band."""
    k = (smooth["fn"] / ridged["fn"]) ** 2
    return dict(line=ridged["ridge_line"] / smooth["ridge_line"] * k, band=ridged["band"] / smooth["band"] * k)


def plot(results: dict, path: Path) -> None:
    """PSDs of the ridged and smooth skins (finest spacing, each law) for each signal."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(len(SIGNALS), len(LAWS), figsize=(10, 2.8 * len(SIGNALS)), squeeze=False,
                             constrained_layout=True)
    for j, law in enumerate(LAWS):
        keys = [k for k in results if k[1] == law]
        if not keys:
            continue
        finest = min(k[2] for k in keys)
        for i, (label, _, _) in enumerate(SIGNALS):
            ax = axes[i, j]
            for skin in SKINS:
                r = results.get((skin, law, finest))
                if r is not None:
                    f, P = np.asarray(r[label]["frequency"]), np.asarray(r[label]["psd"])
                    ax.semilogy(f[1:], P[1:], lw=0.8, label=skin)
            ax.axvspan(60, 500, color="0.9", zorder=0)
            ax.set_title(f"{label}, {law} friction, band spacing {finest * 1e6:g} um", fontsize=9)
            ax.set_xlabel("frequency (Hz)")
            ax.legend(fontsize=7)
    save_figure(fig, path)


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/fingertip_fingerprint")
    p.add_argument("--spacings", type=float, nargs="+", default=[12.5e-6, 6.25e-6, 3.125e-6], help="m")
    p.add_argument("--n-ridges", type=int, default=2)
    p.add_argument("--velocity", type=float, default=0.1, help="scan speed, m/s (0.1: v / ridge period = 252 Hz)")
    p.add_argument("--laws", nargs="+", default=list(LAWS), choices=list(LAWS))
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(preset="fingertip")
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir

    out = ensure_output_dir(args.output)
    analysed = args.duration or 0.05
    results, rows, data = {}, [], {"runs": [], "ratios": []}
    for law in args.laws:
        for h in args.spacings:
            for skin in SKINS:
                cfg = case_config(skin, LAWS[law], h, args.n_ridges, args.velocity, analysed, args.set,
                                  args.preset, args.seed)
                ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
                res = results[(skin, law, h)] = measure(ds, cfg)
                for label, r in res.items():
                    rows.append([law, f"{h * 1e6:g}", skin, label, r["ridge_line"], r["band"], r["fn"], r["peak"],
                                 wall if wall is not None else float("nan")])
                    data["runs"].append(dict(law=law, spacing=h, skin=skin, signal=label, wall_s=wall,
                                             **strip_arrays(r)))
                print(rows[-1], flush=True)
    ratio_rows = []
    for law in args.laws:
        for h in args.spacings:
            if ("ridged", law, h) in results and ("smooth", law, h) in results:
                for label, _, _ in SIGNALS:
                    q = ratios(results[("ridged", law, h)][label], results[("smooth", law, h)][label])
                    ratio_rows.append([law, f"{h * 1e6:g}", label, q["line"], q["band"]])
                    data["ratios"].append(dict(law=law, spacing=h, signal=label, **q))
    table = markdown_table(["friction", "band spacing (um)", "skin", "signal", "power at v/period +-10 % (unit^2)",
                            "60-500 Hz power (unit^2)", "mean Fn (N)", "peak (Hz)", "wall (s)"], rows)
    table += "\n\n" + markdown_table(["friction", "band spacing (um)", "signal",
                                      "ridged/smooth at v/period, per Fn^2", "ridged/smooth 60-500 Hz, per Fn^2"],
                                     ratio_rows)
    finish(out, "fingertip_fingerprint", table, data, cfg)
    plot(results, out / "fingertip_fingerprint_spectra.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
