"""Cost of the viscoelastic skin and the fluid core in the explicit solver, side by side in one run.

Default dynamic preset (20 ridges, flat-topped, surface contact), a sine grating, ``--duration`` of
sliding; each variant is run once to compile, then ``--repeats`` times interleaved with the others, and
the fastest run is kept. Both the wall time and the process CPU time (all threads) are reported: on a
shared, loaded machine the CPU time is the steadier of the two. Prints the time per step, the ratio
to the elastic rigid-base run, and the energy balance of each run.

    python benchmarks/bench_fingertip.py [--duration 0.01] [--repeats 3]
"""
from __future__ import annotations

import argparse
import time

import jax

jax.config.update("jax_enable_x64", True)

from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.solvers.run import run_dynamic, summarize  # noqa: E402

VARIANTS = {
    "elastic, rigid base": {},
    "prony, rigid base": {"material.model": "prony"},
    "elastic, fluid core": {"core.model": "fluid"},
    "prony, fluid core": {"material.model": "prony", "core.model": "fluid"},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=0.01)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    base = {"dynamic.solver": "explicit", "surface.kind": "sine", "surface.wavelength": 0.4e-3, "dynamic.duration": args.duration,
            "loading.ramp_time": 2e-3, "scan.ramp_time": 1e-3}
    ap_repeats = args.repeats
    cfgs = {name: load_config(preset="dynamic", overrides={**base, **over}) for name, over in VARIANTS.items()}
    results = {}
    for name, cfg in cfgs.items():
        results[name] = [run_dynamic(cfg, progress=False), []]
    for _ in range(ap_repeats):
        for name, cfg in cfgs.items():
            t0, c0 = time.perf_counter(), time.process_time()
            run_dynamic(cfg, progress=False)
            results[name][1].append((time.perf_counter() - t0, time.process_time() - c0))
    rows = [(name, min(w for w, _ in walls), min(c for _, c in walls), ds.attrs["steps"], ds.attrs["dt"], summarize(ds))
            for name, (ds, walls) in results.items()]
    ref_w, ref_c = rows[0][1] / rows[0][3], rows[0][2] / rows[0][3]
    print(f"{'variant':24s} {'steps':>6s} {'dt (us)':>8s} {'wall us/step':>12s} {'ratio':>6s} {'cpu us/step':>11s} "
          f"{'ratio':>6s} {'balance':>9s} {'identity':>9s}")
    for name, wall, cpu, steps, dt, s in rows:
        w, c = wall / steps, cpu / steps
        print(f"{name:24s} {steps:6d} {dt * 1e6:8.3f} {w * 1e6:12.1f} {w / ref_w:6.2f} {c * 1e6:11.1f} {c / ref_c:6.2f} "
              f"{s['max_energy_balance_error']:9.2e} {s['energy_identity_error']:9.2e}")

if __name__ == "__main__":
    import _report

    _report.run(main, "bench_fingertip", "Cost of the viscoelastic skin and the fluid core")
