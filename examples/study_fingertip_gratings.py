"""Fingertip study: sine gratings Lambda = 50 um - 2 mm at 20-200 mm/s on the ``fingertip`` preset.

For each grating wavelength Lambda and scan speed v the ridged fingertip (rounded crests on the
6.25 um contact band, Prony skin, fluid core, force control) slides over a sine grating; the
fluid pressure's spectrum is searched for its strongest peak above ``--fmin`` and for the line
at v / Lambda (power within +-1.5 bins). The table gives v / Lambda, the strongest peak, whether
it sits in the bin of v / Lambda, the line's power and its share of the total, and the spatial
frequency of the peak (f / v, 1/m) so that the invariance with speed can be read off.

Each case runs ``--n-ridges`` of the section (their share of the normal force and of the core's mass)
with the reduced-order solver, over ``--periods`` grating periods (at least ``--duration``, default
20 ms, at most ``--longest``); ``--spacings`` repeats every case at other contact-band node spacings
for mesh convergence. A figure overlays each wavelength's spectra at every speed against f / v.

Run: ``python examples/study_fingertip_gratings.py [-o DIR] [--wavelengths ...] [--velocities ...]
[--spacings ...] [--n-ridges 2] [--solver modal|explicit]`` (docs/studies-fingertip.md).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from study_common import (FINGERTIP_SETTLE, finish, markdown_table, parser, save_figure, section_config, simulate,
                          spectrum_of, strip_arrays)

def grating_config(lam: float, v: float, n_ridges: int, analysed: float, amplitude: float = 1e-6,
                   extra: list[str] | None = None, preset: str = "fingertip", solver: str = "modal",
                   settle: float = FINGERTIP_SETTLE):
    """The reduced fingertip configuration of one grating (:func:`study_common.section_config`)."""
    ov = {"scan.velocity": v, "surface.kind": "sine", "surface.wavelength": lam, "surface.amplitude": amplitude,
          "dynamic.solver": solver}
    cfg = section_config(ov, n_ridges, analysed, extra, preset, settle)
    return cfg.replace(**{"spectrum.segment_duration": analysed, "spectrum.band_low": 0.0,
                          "spectrum.band_high": min(0.45 * cfg.dynamic.sample_rate, 4 * v / lam)})


def grating_line(ds, cfg, signal: str = "pressure", fmin: float = 300.0) -> dict:
    """Strongest peak above ``fmin``, the line at v / Lambda and its harmonics in ``signal``.

    Returns the strongest peak (Hz), whether it is in the bin of v / Lambda (``in_bin``) or of one of
    its harmonics ``k v / Lambda`` (``harmonic`` = k, 0 when neither), the line's power within
    +-1.5 bins and its share of the power above ``fmin``, and ``comb_share``: the share of that power
    within +-1.5 bins of every harmonic below the top of the spectrum.
    """
    v, lam = cfg.scan.velocity, cfg.surface.wavelength
    r = spectrum_of(ds, cfg, signal)
    f, P, df = np.asarray(r["frequency"]), np.asarray(r["psd"]), float(r["df"])
    f0 = v / lam
    above = f >= fmin
    peak = float(f[above][np.argmax(P[above])])
    total = max(float(np.sum(P[above]) * df), 1e-300)
    near = np.abs(f - f0) <= 1.5 * df
    line = float(np.sum(P[near]) * df)
    k = max(1, int(round(peak / f0)))
    comb = np.zeros_like(f, dtype=bool)
    for j in range(1, int(f[-1] / f0) + 1):
        comb |= np.abs(f - j * f0) <= 1.5 * df
    return dict(expected=f0, peak=peak, df=df, in_bin=bool(abs(peak - f0) <= df),
                harmonic=k if abs(peak - k * f0) <= df else 0, line_power=line, line_share=line / total,
                comb_share=float(np.sum(P[comb & above]) * df) / total, spatial=peak / v, frequency=f, psd=P)


def plot_spatial_spectra(spectra: dict, path: Path) -> None:
    """One panel per wavelength: the PSDs of every speed against spatial frequency ``f / v`` (1/m)."""
    import matplotlib.pyplot as plt

    lams = sorted({k[0] for k in spectra})
    fig, axes = plt.subplots(len(lams), 1, figsize=(6.5, 1.9 * len(lams) + 0.6), squeeze=False, sharex=True)
    for ax, lam in zip(axes[:, 0], lams):
        for (lk, v, h), (f, P) in sorted(spectra.items()):
            if lk == lam and f is not None and len(f) > 1:
                ax.loglog(np.asarray(f)[1:] / v, np.asarray(P)[1:], lw=0.8, label=f"{v * 1e3:g} mm/s, {h * 1e6:g} um")
        ax.axvline(1.0 / lam, color="k", ls=":", lw=0.8)
        ax.set_ylabel("PSD")
        ax.set_title(f"Lambda = {lam * 1e6:g} um (dotted: 1/Lambda)", fontsize=9)
        ax.legend(fontsize=6, ncol=2)
    axes[-1, 0].set_xlabel("spatial frequency f / v (1/m)")
    save_figure(fig, path)


def analysed_duration(lam: float, v: float, shortest: float, periods: float, longest: float) -> float:
    """Analysed record (s): ``periods`` grating periods ``lam / v``, within ``[shortest, longest]``."""
    return float(min(max(shortest, periods * lam / v), longest))


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/fingertip_gratings")
    p.add_argument("--wavelengths", type=float, nargs="+", default=[50e-6, 100e-6, 200e-6, 400e-6, 800e-6, 2e-3],
                   help="m")
    p.add_argument("--velocities", type=float, nargs="+", default=[0.02, 0.05, 0.1, 0.2], help="m/s")
    p.add_argument("--spacings", type=float, nargs="+", default=[None],
                   help="contact-band node spacings to run each case at, m (default: the preset's)")
    p.add_argument("--n-ridges", type=int, default=2)
    p.add_argument("--signal", default="pressure")
    p.add_argument("--solver", default="modal", choices=("modal", "explicit"))
    p.add_argument("--periods", type=float, default=10.0, help="grating periods per analysed record")
    p.add_argument("--longest", type=float, default=0.1, help="longest analysed record, s")
    p.add_argument("--settle", type=float, default=FINGERTIP_SETTLE, help="settling time after the ramps, s")
    p.add_argument("--min-line", type=float, default=50.0,
                   help="skip cases whose v / Lambda is below this, Hz (they need records of many times --longest)")
    p.set_defaults(preset="fingertip")
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir

    out = ensure_output_dir(args.output)
    spectra = {}
    shortest = args.duration or 20e-3
    rows, data = [], {"runs": []}
    for v in args.velocities:
        for lam in args.wavelengths:
            if v / lam < args.min_line:
                continue
            for h in args.spacings:
                extra = list(args.set) + ([f"mesh.contact_spacing={h}"] if h else [])
                analysed = analysed_duration(lam, v, shortest, args.periods, args.longest)
                cfg = grating_config(lam, v, args.n_ridges, analysed, extra=extra, solver=args.solver,
                                     settle=args.settle, preset=args.preset)
                ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
                res = grating_line(ds, cfg, args.signal, fmin=0.5 * v / lam)
                spectra[(lam, v, cfg.mesh.contact_spacing)] = (res["frequency"], res["psd"])
                rows.append([f"{lam * 1e6:g}", f"{v * 1e3:g}", f"{cfg.mesh.contact_spacing * 1e6:g}", res["expected"],
                             res["peak"], res["df"], res["harmonic"] or "none", res["line_power"],
                             res["line_share"], res["comb_share"], res["spatial"],
                             wall if wall is not None else float("nan")])
                data["runs"].append(dict(wavelength=lam, velocity=v, spacing=cfg.mesh.contact_spacing, wall_s=wall,
                                         **strip_arrays(res)))
                print(rows[-1], flush=True)
    table = markdown_table(["Lambda (um)", "v (mm/s)", "band spacing (um)", "v/Lambda (Hz)", "strongest peak (Hz)",
                            "df (Hz)", "peak at k v/Lambda: k", "line power", "line share", "comb share",
                            "peak f/v (1/m)", "wall (s)"], rows)
    finish(out, "fingertip_gratings", table, data, cfg)
    plot_spatial_spectra(spectra, out / "fingertip_gratings_spatial.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
