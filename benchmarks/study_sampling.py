"""How the recording of the signals moves their band power (docs/theory/sampling.md).

For each case one run is recorded three ways, on the same time steps: instantaneous values at 20 kHz
(``dynamic.sampling = "instant"``), interval means at 20 kHz (``"mean"``, the default), and instantaneous values
at every step (``dynamic.sample_rate = 1 / dt``), the reference: the discrete signal itself, with nothing folded.
The table gives, per signal, the 60-500 Hz power (Welch, ``ridgedyn.analysis.spectra.psd`` with its defaults,
over the steady window) of the two 20 kHz records relative to the reference's, and the strongest peak of each.

    python benchmarks/study_sampling.py [--duration 0.1] [--cases dynamic,dynamic-explicit,main]
    python benchmarks/study_sampling.py --duration 0.06 --cases fingertip

About 2 min on a 2-core machine for the first three cases (the explicit case is the longest); the whole fingertip
preset over 60 ms takes about 2 min more. The last column is the strongest peak above 2 kHz: a line that the 20 kHz
records show at ``fs - f`` is content at ``f`` above their Nyquist frequency, folded.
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
from ridgedyn.solvers.run import run_dynamic  # noqa: E402

FS = 20000.0
#: (preset, solver, steps per 20 kHz sample)
CASES = {"dynamic": ("dynamic", "modal", 8), "dynamic-explicit": ("dynamic", "explicit", 32),
         "main": ("fingertip_section", "modal", 8), "fingertip": ("fingertip", "modal", 8)}
SIGNALS = ("normal_force", "friction_force", "pressure", "base_sensor_pressure")


def _run(preset: str, solver: str, n_sub: int, fs: float, sampling: str, duration: float | None):
    dt = 1.0 / FS / n_sub
    over = {"dynamic.solver": solver, "dynamic.sample_rate": fs, "dynamic.sampling": sampling,
            ("dynamic.modal_dt" if solver == "modal" else "dynamic.dt"): dt}
    if duration:
        over["dynamic.duration"] = duration
    cfg = load_config(preset=preset, overrides=over)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_dynamic(cfg, progress=False, warn_stick=False)


def _spectrum(ds, name: str, t0: float):
    keep = ds["time"].values >= t0
    x = np.asarray(ds[name].values, float)[keep]
    f, P = psd(x - x.mean(), float(ds.attrs["sample_rate"]))
    return f, P


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=0.1, help="simulated time of each run (s); 0: the preset's")
    ap.add_argument("--cases", default=",".join(CASES), help="comma-separated: " + ", ".join(CASES))
    args = ap.parse_args(argv)
    for case in args.cases.split(","):
        preset, solver, n = CASES[case]
        t = time.perf_counter()
        runs = {k: _run(preset, solver, n, fs, mode, args.duration or None)
                for k, (fs, mode) in {"instant": (FS, "instant"), "mean": (FS, "mean"),
                                      "every step": (FS * n, "instant")}.items()}
        t0 = float(runs["mean"].attrs["steady_from"])
        print(f"\n{case}: preset {preset}, {solver} solver, dt {1 / FS / n * 1e6:.4g} us, "
              f"{runs['mean'].sizes['time'] / FS:.3g} s from {t0 * 1e3:.3g} ms ({time.perf_counter() - t:.0f} s)")
        print("| signal | 60-500 Hz, every step | instant / every step | mean / every step | strongest peak (Hz): "
              "every step, instant, mean | above 2 kHz (Hz): every step, instant, mean |")
        print("|---|---|---|---|---|---|")
        for name in SIGNALS:
            spec = {k: _spectrum(ds, name, t0) for k, ds in runs.items()}
            band = {k: band_power(f, P, 60.0, 500.0) for k, (f, P) in spec.items()}
            ref = band["every step"]
            peak = {k: f[1:][np.argmax(P[1:][f[1:] <= FS / 2])] for k, (f, P) in spec.items()}
            high = {k: f[np.argmax(np.where(f > 2000.0, P, 0.0))] for k, (f, P) in spec.items()}
            print(f"| {name} | {ref:.4g} | {band['instant'] / ref:.3f} | {band['mean'] / ref:.4f} | "
                  f"{peak['every step']:.0f}, {peak['instant']:.0f}, {peak['mean']:.0f} | "
                  f"{high['every step']:.0f}, {high['instant']:.0f}, {high['mean']:.0f} |")


if __name__ == "__main__":
    main()
