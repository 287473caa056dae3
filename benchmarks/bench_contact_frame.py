"""Benchmark: what Coulomb's law in the surface's frame costs against the small-slope law (``contact.frame``).

The same run in both frames, on a set-up built once per frame, timed side by side: each run once to compile,
then ``--repeat`` times interleaved (small-slope, surface, small-slope, ...), the best of each. Cases: the
``dynamic`` preset's random surface (4 ridges, 60 ms) with each solver, and the main job's section
(``fingertip_section``, 30 ms of it) with the modal solver. Run:
``python benchmarks/bench_contact_frame.py [--repeat R] [--write-docs]``.
"""
from __future__ import annotations

import argparse
import time
import warnings

import jax

jax.config.update("jax_enable_x64", True)

from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.solvers.run import build_any_setup, run_dynamic  # noqa: E402

CASES = [
    ("dynamic, 4 ridges, random surface, 60 ms, explicit", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "dynamic.duration": 0.06, "dynamic.solver": "explicit"}),
    ("dynamic, 4 ridges, random surface, 60 ms, modal", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "dynamic.duration": 0.06, "dynamic.solver": "modal"}),
    ("fingertip_section (the main job's), 30 ms, modal", "fingertip_section",
     {"dynamic.duration": 0.03, "spectrum.start_time": 0.02}),
]
FRAMES = ("small_slope", "surface")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    print(f"{'case':<52}{'small_slope':>13}{'surface':>11}  surface / small_slope")
    for label, preset, ov in CASES:
        cfgs = {f: load_config(preset=preset, overrides={**ov, "contact.frame": f, "output.figures": False})
                for f in FRAMES}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            setups = {f: build_any_setup(cfgs[f]) for f in FRAMES}
            best = {}
            for k in range(a.repeat + 1):
                for f in FRAMES:
                    t0 = time.perf_counter()
                    run_dynamic(cfgs[f], setup=setups[f], progress=False)
                    dt = time.perf_counter() - t0
                    if k > 0:   # the first run of each compiles
                        best[f] = min(best.get(f, dt), dt)
        print(f"{label:<52}{best['small_slope']:>11.2f} s{best['surface']:>9.2f} s  {best['surface'] / best['small_slope']:.3f}",
              flush=True)


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_contact_frame", "Contact frame: surface against small-slope")
