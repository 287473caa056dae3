"""Sweep throughput: executor overhead per point, and parallel speed-up on real dynamic points.

Usage::

    python benchmarks/bench_sweep.py [--points 16] [--workers 2] [--dynamic 4]

Prints wall-clock seconds (best of one run each: sweeps are long-running by
nature) for

1. a cheap runner (a 200-sample synthetic dataset, no physics) through the
   serial, local-process and Dask-LocalCluster executors: the per-point cost
   of the sweep machinery itself (spawning, pickling, atomic netCDF writes,
   combination);
2. ``--dynamic`` real dynamic points (3 ridges, 2 ms, ``--preset dynamic``)
   in one process versus ``--workers`` processes: the parallel speed-up.

Numbers depend on the machine and its load; the script prints its core count.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
os.environ["PYTHONPATH"] = f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"  # workers import this file


def cheap_runner(cfg):
    import numpy as np
    import xarray as xr

    t = np.arange(200) * 1e-4
    f = cfg.friction.mu_static * np.sin(2 * np.pi * 100 * t)
    return xr.Dataset({"f": ("time", f)}, coords={"time": t}), {"rms": float(np.sqrt(np.mean(f ** 2)))}


def _timed(fn):
    t0 = time.perf_counter()
    res = fn()
    return time.perf_counter() - t0, res


def main():
    from ridgedyn.config import load_config
    from ridgedyn.apps.sweep.executors import default_workers
    from ridgedyn.apps.sweep import run_sweep
    from ridgedyn import enable_x64

    enable_x64()  # dynamic points run in this process too: 64-bit JAX

    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dynamic", type=int, default=4, help="dynamic points (0 = skip)")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    base = load_config(overrides={"friction.mu_kinetic": 0.05, "output.figures": False})
    param = [f"friction.mu_static=0.1:0.5:{a.points}"]
    print(f"cores available: {default_workers()}, workers used: {a.workers}")
    print(f"[1] {a.points} cheap points (sweep machinery only)")
    rows = [("serial (in process)", dict(workers=1)),
            (f"local processes x{a.workers}", dict(workers=a.workers)),
            (f"dask LocalCluster x{a.workers}", dict(scheduler="local", workers=a.workers))]
    for name, kw in rows:
        d = tmp / name.split()[0]
        dt, res = _timed(lambda: run_sweep(base, param, "bench_sweep:cheap_runner", d, progress=False, **kw))
        dt2, res2 = _timed(lambda: run_sweep(base, param, "bench_sweep:cheap_runner", d, progress=False, **kw))
        assert res.done == a.points and res2.skipped == a.points
        print(f"    {name:28s} {dt:7.2f} s  ({dt / a.points * 1e3:6.1f} ms/point); resume of the finished "
              f"sweep {dt2:5.2f} s")
    if a.dynamic:
        try:
            import ridgedyn.solvers.run  # noqa: F401
        except ImportError:
            print("[2] skipped: ridgedyn.solvers.run not available")
        else:
            dyn = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 2e-3,
                                                            "dynamic.solver": "explicit",
                                                            "friction.mu_kinetic": 0.05, "output.figures": False})
            p = [f"friction.mu_static=0.1:0.5:{a.dynamic}"]
            print(f"[2] {a.dynamic} dynamic points (3 ridges, 2 ms each)")
            t1, _ = _timed(lambda: run_sweep(dyn, p, "dynamic", tmp / "d1", workers=1, progress=False))
            tn, _ = _timed(lambda: run_sweep(dyn, p, "dynamic", tmp / "dn", workers=a.workers, progress=False))
            print(f"    one process: {t1:7.2f} s; {a.workers} processes: {tn:7.2f} s; speed-up {t1 / tn:.2f}x")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_sweep", "Sweeps")
