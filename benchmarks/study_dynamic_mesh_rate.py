"""Observed convergence order of the dynamic band power under uniform mesh refinement.

The flat-topped default (``dynamic`` preset) over the coherent grating of the slow mesh-convergence
test (wavelength = ridge period, v = 40 mm/s, 1 um amplitude), at three mesh levels
(``mesh.size`` / 1, / 2, / 4). Prints the 60-500 Hz band power of the pressure proxy, the mean
normal force, the observed order p = log2(d01 / d12) and the Richardson-extrapolated limit.

Four ridges and 0.085 s keep the finest level affordable (~9 min on 2 cores); the 20-ridge
comparison of the default with one refinement is the slow test.

Run: python benchmarks/study_dynamic_mesh_rate.py [--ridges 4] [--duration 0.085] [--levels 3]
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_dynamics_slow import COHERENT, _band  # noqa: E402

from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize  # noqa: E402

import ridgedyn  # noqa: E402

ridgedyn.enable_x64()  # the explicit dynamics needs 64-bit JAX


def richardson(q0: float, q1: float, q2: float) -> tuple[float, float]:
    """Observed order (in halvings of h) and extrapolated limit of three equally refined values."""
    d01, d12 = q1 - q0, q2 - q1
    r = d01 / d12
    if not r > 1:
        return float("nan"), float("nan")
    return math.log2(r), q2 + d12 / (r - 1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ridges", type=int, default=4)
    ap.add_argument("--duration", type=float, default=0.085)
    ap.add_argument("--levels", type=int, default=3)
    a = ap.parse_args()
    cfg = load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": a.ridges, "dynamic.solver": "explicit",
                                                   "dynamic.duration": a.duration})
    rows = []
    for lvl in range(a.levels):
        c = cfg.replace(**{"mesh.size": cfg.mesh.size / 2 ** lvl})
        t = time.perf_counter()
        su = build_setup(c)
        ds = run_dynamic(c, setup=su, progress=False)
        power, peaks, *_ = _band(ds)
        fn = summarize(ds)["mean_normal_force"]
        rows.append((power, fn))
        print(f"level {lvl}: {ds.attrs['ndof']} dofs, dt {su.dt * 1e6:.3f} us, band power {power:.5g} Pa^2, "
              f"peaks {peaks} Hz, mean normal force {fn:.5g} N, wall {time.perf_counter() - t:.0f} s", flush=True)
    if len(rows) >= 3:
        for name, k in (("band power", 0), ("mean normal force", 1)):
            p, lim = richardson(*(r[k] for r in rows[-3:]))
            errs = ", ".join(f"{r[k] / lim - 1:+.1%}" for r in rows)
            print(f"{name}: observed order {p:.2f}, extrapolated {lim:.5g}; levels vs limit: {errs}")


if __name__ == "__main__":
    import _report

    _report.run(main, "study_dynamic_mesh_rate", "Dynamic mesh-convergence rate")
