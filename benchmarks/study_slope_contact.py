"""What the small-slope contact leaves out: the explicit solver with Coulomb's law in the surface's own frame
(``contact.frame = 'surface'``) against the small-slope law (the default), on the same runs
(docs/theory/explicit-dynamics.md).

The small-slope law applies the contact force along -y and the friction along x, with ``|Ft| <= mu Fn`` between
them; the surface frame applies it on the surface's tilted tangent ``t`` and normal ``n``
(:func:`ridgedyn.physics.contact.correct_surface_frame`). On a flat surface the two are the same corrector
(``tests/test_slope_contact_study.py`` checks it to the bit). The table gives each signal's 60-500 Hz power
(Welch over the steady window, from ``spectrum.start_time``) with the surface-frame law over the small-slope one.

    python benchmarks/study_slope_contact.py            # the quick cases, a few seconds each
    python benchmarks/study_slope_contact.py --main     # also the main job's section (about 10 min a run)
"""
from __future__ import annotations

import argparse
import time
import warnings

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.solvers.run import run_dynamic  # noqa: E402

SIGNALS = ("pressure", "normal_force", "friction_force")

#: (label, preset, overrides): the quick cases
CASES = [
    ("dynamic, 4 ridges, random surface, stick-slip", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
    ("the same, mu = 0.05: every node slides", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "friction.mu_static": 0.05, "friction.mu_kinetic": 0.05,
      "dynamic.duration": 0.03, "spectrum.start_time": 0.01}),
    ("dynamic, 4 ridges, 400 um, 1 um grating, 50 mm/s", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "sine", "surface.wavelength": 4e-4, "surface.amplitude": 1e-6,
      "scan.velocity": 0.05, "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
    ("dynamic, 4 ridges, 400 um, 4 um grating, 50 mm/s", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "sine", "surface.wavelength": 4e-4, "surface.amplitude": 4e-6,
      "scan.velocity": 0.05, "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
]
MAIN = ("the main job's section, random texture, 80 ms", "fingertip_section",
        {"surface.kind": "random", "dynamic.duration": 0.08})


def band(y, fs, lo=60.0, hi=500.0) -> float:
    f, P = scipy.signal.welch(y - y.mean(), fs, nperseg=min(len(y), int(fs * 0.05)), window="hann")
    m = (f >= lo) & (f <= hi)
    return float(np.sum(P[m]) * (f[1] - f[0]))


def run(preset: str, overrides: dict, tilted: bool):
    """One explicit run of ``preset`` with ``overrides``, with the law in the surface's frame (``tilted``) or the
    small-slope one."""
    cfg = load_config(preset=preset, overrides={"dynamic.solver": "explicit", **overrides, "output.figures": False,
                                                "contact.frame": "surface" if tilted else "small_slope"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_dynamic(cfg, progress=False), cfg


def compare(preset: str, overrides: dict) -> dict:
    """Per signal: the 60-500 Hz power with the tilted law over the shipped one, and both means."""
    out = {}
    for tilted in (False, True):
        ds, cfg = run(preset, overrides, tilted)
        t = ds["time"].values
        sel = t >= cfg.spectrum.start_time
        fs = 1.0 / (t[1] - t[0])
        out[tilted] = {k: (float(ds[k].values[sel].mean()), band(ds[k].values[sel], fs)) for k in SIGNALS}
    return {k: {"band_ratio": out[True][k][1] / out[False][k][1], "mean": out[True][k][0],
                "mean_shipped": out[False][k][0]} for k in SIGNALS}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--main", action="store_true", help="also the main job's section (about 10 min a run)")
    args = ap.parse_args()
    print("| case | " + " | ".join(f"{k}, 60-500 Hz power, surface / small_slope" for k in SIGNALS) + " |")
    print("|---|" + "---|" * len(SIGNALS))
    for label, preset, ov in CASES + ([MAIN] if args.main else []):
        t0 = time.perf_counter()
        r = compare(preset, ov)
        print(f"| {label} | " + " | ".join(f"{r[k]['band_ratio']:.3f}" for k in SIGNALS) +
              f" |   ({time.perf_counter() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
