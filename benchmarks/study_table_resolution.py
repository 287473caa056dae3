"""How finely a random texture must be tabulated (docs/theory/surfaces.md).

A random profile is a Fourier series (``ridgedyn.physics.random_surface.selfaffine_modes``); the solvers read it from a
table of ``surface.points_per_lambda_min`` points per shortest wavelength, interpolated by C1 cubic Hermite pieces.
Part 1 measures the table's error against the series itself, in height and in slope, for three textures. Part 2
runs the dynamic cases at several table resolutions and gives each output relative to the finest table's.

    python benchmarks/study_table_resolution.py [--points 8,16,32,64] [--cases main,fingertip]
        [--fingertip-duration 0.05]

Part 1 takes seconds. Part 2 takes about 20 s a run for ``main`` (the main job's section) and about 1.5 min a run for
``fingertip`` (the whole preset, 50 ms analysed from 20 ms) on a 2-core machine.
"""
from __future__ import annotations

import argparse
import time
import warnings

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402

from ridgedyn.analysis.spectra import band_power, psd  # noqa: E402
from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.physics.random_surface import fourier_height, random_selfaffine, selfaffine_modes  # noqa: E402
from ridgedyn.solvers.run import run_dynamic, summarize  # noqa: E402

#: (name, rms (m), Hurst exponent, lambda_min (m), lambda_max (m)) over 20 mm
TEXTURES = (("fingertip preset, 0.1-0.4 mm", 0.5e-6, 0.8, 0.1e-3, 0.4e-3),
            ("fingerprint study, 50-300 um", 0.5e-6, 0.8, 50e-6, 300e-6),
            ("schema default, 0.4-2 mm", 0.5e-6, 0.8, 0.4e-3, 2e-3))
#: dynamic cases: (preset, extra overrides)
CASES = {"main": ("fingertip_section", {}),
         "fingertip": ("fingertip", {"spectrum.start_time": 0.02})}
SIGNALS = ("pressure", "normal_force", "friction_force")


def table_errors(points: list[int]) -> None:
    """Part 1: rms errors of the table's height and slope against the series, relative to the profile's rms."""
    print("| texture | points per lambda_min | table spacing (um) | height error (rms / max) | "
          "slope error (rms / max) |")
    print("|---|---|---|---|---|")
    x = np.random.default_rng(1).uniform(0.0, 0.02, 20000)
    for name, rms, hurst, lmin, lmax in TEXTURES:
        modes = selfaffine_modes(rms, hurst, lmin, lmax, 0.02)
        z, dz = fourier_height(modes, x)
        eh, es = [], []
        for p in points:
            s = random_selfaffine(rms, hurst, lmin, lmax, 0.02, 0, p)
            e, g = s.height_np(x) - z, s.slope_np(x) - dz
            eh.append(np.std(e) / np.std(z))
            es.append(np.std(g) / np.std(dz))
            print(f"| {name} | {p} | {float(s.dx) * 1e6:.3g} | {eh[-1]:.2e} / {np.abs(e).max() / np.std(z):.2e} | "
                  f"{es[-1]:.2e} / {np.abs(g).max() / np.std(dz):.2e} |")
        rh, rs = (-np.polyfit(np.log(points), np.log(v), 1)[0] for v in (eh, es))
        print(f"| {name} | fitted order | | {rh:.2f} | {rs:.2f} |")


def measure(ds, t0: float) -> dict:
    """Band power (60-500 Hz) and strongest peak of each signal from ``t0`` (s), and the run's means
    (:func:`ridgedyn.solvers.run.summarize`)."""
    keep = ds["time"].values >= t0
    out = summarize(ds)
    for name in SIGNALS:
        x = np.asarray(ds[name].values, float)[keep]
        f, P = psd(x - x.mean(), float(ds.attrs["sample_rate"]))
        out[name] = band_power(f, P, 60.0, 500.0)
        out[name + " peak"] = float(f[1:][np.argmax(P[1:])])
    return out


def run_case(case: str, points: int, duration: float | None = None, overrides: dict | None = None) -> dict:
    """One run of ``case`` (:data:`CASES`) on a table of ``points`` points per lambda_min, ``duration`` s (None: the
    preset's, or 50 ms for ``fingertip``), with further ``overrides``: :func:`measure` of it, with its wall time (s)."""
    preset, extra = CASES[case]
    over = {**extra, "surface.points_per_lambda_min": points, **(overrides or {})}
    if duration or case == "fingertip":
        over["dynamic.duration"] = duration or 0.05
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cfg = load_config(preset=preset, overrides=over)
        ds = run_dynamic(cfg, progress=False, warn_stick=False)
    out = measure(ds, cfg.spectrum.start_time or float(ds.attrs["steady_from"]))
    return {**out, "wall": time.perf_counter() - t}


def dynamic(case: str, points: list[int], fingertip_duration: float) -> None:
    """Part 2: one run per table resolution; every output relative to the finest table's."""
    rows = {}
    for p in points:
        rows[p] = run_case(case, p, fingertip_duration if case == "fingertip" else None)
        print(f"{case}: {p} points per lambda_min in {rows[p]['wall']:.0f} s", flush=True)
    ref = rows[max(points)]
    print(f"\n{case} (preset {CASES[case][0]}), relative to {max(points)} points per lambda_min:")
    print("| points per lambda_min | " + " | ".join(f"{s}, 60-500 Hz" for s in SIGNALS) +
          " | pressure peak (Hz) | mean Fn | mean Ft | stick fraction | slip events |")
    print("|---|" + "---|" * (len(SIGNALS) + 5))
    for p, r in rows.items():
        rel = " | ".join(f"{r[s] / ref[s] - 1:+.3%}" if p != max(points) else f"{r[s]:.4g}" for s in SIGNALS)
        fn, ft = ((f"{r[k] / ref[k] - 1:+.2e}" if p != max(points) else f"{r[k]:.6g}")
                  for k in ("mean_normal_force", "mean_friction_force"))
        print(f"| {p} | {rel} | {r['pressure peak']:.0f} | {fn} | {ft} | {r['stick_fraction']:.4f} | "
              f"{r['slip_events']:.0f} |")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", default="8,16,32,64", help="comma-separated table points per lambda_min")
    ap.add_argument("--cases", default=",".join(CASES), help="comma-separated dynamic cases (" + ", ".join(CASES) +
                    "); empty for part 1 only")
    ap.add_argument("--fingertip-duration", type=float, default=0.05, help="simulated time of a fingertip run (s)")
    args = ap.parse_args(argv)
    points = sorted(int(p) for p in args.points.split(","))
    table_errors(points)
    for case in filter(None, args.cases.split(",")):
        dynamic(case, points, args.fingertip_duration)


if __name__ == "__main__":
    main()
