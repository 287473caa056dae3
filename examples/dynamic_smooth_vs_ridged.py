"""Smooth versus ridged skin on the same random surface: forces, stick fraction and 60-500 Hz pressure power.

Run: python examples/dynamic_smooth_vs_ridged.py [--duration 0.1]
Uses examples/dynamic_random.toml (ridged, tips in contact) and examples/dynamic_smooth.toml
(flat skin, every top node in contact); both on the ``dynamic`` preset mesh.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ridgedyn.analysis import spectra
from ridgedyn.config import load_config
from ridgedyn.solvers.run import run_dynamic, summarize

import ridgedyn  # noqa: E402

ridgedyn.enable_x64()  # the dynamics compute in float64

HERE = Path(__file__).parent


def band_power(ds, lo=60.0, hi=500.0):
    """Power of the pressure in [lo, hi] Hz (Pa^2) over the steady window: the package's Welch PSD and band."""
    t = ds["time"].values
    p = ds["pressure"].values[t >= ds.attrs["steady_from"]]
    f, P = spectra.psd(p - p.mean(), float(ds.attrs["sample_rate"]))
    return spectra.band_power(f, P, lo, hi)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=0.1)
    a = ap.parse_args()
    for name in ("dynamic_random.toml", "dynamic_smooth.toml"):
        cfg = load_config(HERE / name, preset="dynamic", overrides={"dynamic.duration": a.duration})
        ds = run_dynamic(cfg)
        s = summarize(ds)
        print(f"{name:22s} contact nodes {ds.sizes['contact']:3d}: normal {s['mean_normal_force']:.4f} N, "
              f"friction {s['mean_friction_force']:.4f} N, stick fraction {s['stick_fraction']:.3f}, "
              f"60-500 Hz pressure power {band_power(ds):.4g} Pa^2")


if __name__ == "__main__":
    main()
