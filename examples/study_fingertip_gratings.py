"""Fingertip study: sine gratings Lambda = 50 um - 2 mm at 20-200 mm/s on the ``fingertip`` preset.

For each grating wavelength Lambda and scan speed v the ridged fingertip (rounded crests on the
6.25 um contact band, Prony skin, fluid core, force control) slides over a sine grating; the
fluid pressure's spectrum is searched for its strongest peak above ``--fmin`` and for the line
at v / Lambda (power within +-1.5 bins). The table gives v / Lambda, the strongest peak, whether
it sits in the bin of v / Lambda, the line's power and its share of the total, and the spatial
frequency of the peak (f / v, 1/m) so that the invariance with speed can be read off.

Run: ``python examples/study_fingertip_gratings.py [-o DIR] [--wavelengths ...] [--velocities ...]
[--n-ridges 2] [--duration 2e-3]`` (reduced sizes by default: the explicit step of the contact band is
about 49 ns, see docs/studies-fingertip.md).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from study_common import finish, make_config, markdown_table, parser, simulate, spectrum_of, strip_arrays

#: load and scan ramps of the reduced runs (s): short, the Prony skin's 4 ms term damps the start
RAMPS = {"loading.ramp_time": 0.5e-3, "scan.ramp_time": 0.2e-3}


def grating_config(lam: float, v: float, n_ridges: int, analysed: float, amplitude: float = 1e-6,
                   extra: list[str] | None = None, preset: str = "fingertip"):
    """The reduced fingertip configuration of one grating: ``n_ridges`` ridges carrying their share of 0.75 N."""
    ov = {"geometry.n_ridges": n_ridges, "scan.velocity": v, "surface.kind": "sine", "surface.wavelength": lam,
          "surface.amplitude": amplitude, "loading.normal_force": 0.75 * n_ridges / 20, **RAMPS}
    cfg = make_config(ov, extra, analysed=analysed, preset=preset)
    start = RAMPS["loading.ramp_time"] + RAMPS["scan.ramp_time"] + 0.3e-3
    return cfg.replace(**{"dynamic.duration": start + analysed, "spectrum.start_time": start,
                          "spectrum.segment_duration": analysed, "spectrum.band_low": 0.0,
                          "spectrum.band_high": min(0.45 * cfg.dynamic.sample_rate, 4 * v / lam)})


def grating_line(ds, cfg, signal: str = "pressure", fmin: float = 300.0) -> dict:
    """Strongest peak above ``fmin`` and the line at v / Lambda of ``signal`` (Hz, power, bin check)."""
    v, lam = cfg.scan.velocity, cfg.surface.wavelength
    r = spectrum_of(ds, cfg, signal)
    f, P, df = np.asarray(r["frequency"]), np.asarray(r["psd"]), float(r["df"])
    f0 = v / lam
    above = f >= fmin
    peak = float(f[above][np.argmax(P[above])])
    near = np.abs(f - f0) <= 1.5 * df
    line = float(np.sum(P[near]) * df)
    return dict(expected=f0, peak=peak, df=df, in_bin=bool(abs(peak - f0) <= df), line_power=line,
                line_share=line / max(float(np.sum(P[above]) * df), 1e-300), spatial=peak / v)


def main(argv=None) -> int:
    p = parser(__doc__.splitlines()[0], "results/studies/fingertip_gratings")
    p.add_argument("--wavelengths", type=float, nargs="+", default=[50e-6, 100e-6, 200e-6, 400e-6], help="m")
    p.add_argument("--velocities", type=float, nargs="+", default=[0.1, 0.2], help="m/s")
    p.add_argument("--n-ridges", type=int, default=2)
    p.add_argument("--signal", default="pressure")
    args = p.parse_args(argv)
    from ridgedyn.files import ensure_output_dir

    out = ensure_output_dir(args.output)
    analysed = args.duration or 2e-3
    rows, data = [], {"runs": []}
    for v in args.velocities:
        for lam in args.wavelengths:
            cfg = grating_config(lam, v, args.n_ridges, analysed, extra=args.set, preset=args.preset
                                 if args.preset != "dynamic" else "fingertip")
            ds, wall = simulate(cfg, Path(args.cache), use_cache=not args.no_cache)
            res = grating_line(ds, cfg, args.signal, fmin=0.5 * v / lam)
            rows.append([f"{lam * 1e6:g}", f"{v * 1e3:g}", res["expected"], res["peak"], res["df"],
                         "yes" if res["in_bin"] else "no", res["line_power"], res["line_share"],
                         res["spatial"], wall if wall is not None else float("nan")])
            data["runs"].append(dict(wavelength=lam, velocity=v, wall_s=wall, **strip_arrays(res)))
            print(rows[-1], flush=True)
    table = markdown_table(["Lambda (um)", "v (mm/s)", "v/Lambda (Hz)", "strongest peak (Hz)", "df (Hz)",
                            "in v/Lambda bin", "line power", "line share", "peak f/v (1/m)", "wall (s)"], rows)
    finish(out, "fingertip_gratings", table, data, cfg)
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
