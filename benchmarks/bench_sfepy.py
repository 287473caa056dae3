"""Per-step cost of an independent FE code's explicit elastodynamics (sfepy) at our DOF count.

sfepy is NOT a dependency: install it in a separate environment and pass its interpreter::

    python -m venv /tmp/sfepy-venv && /tmp/sfepy-venv/bin/pip install sfepy
    python benchmarks/bench_sfepy.py --sfepy-python /tmp/sfepy-venv/bin/python

It runs sfepy's central-difference solver (``ts.central_difference``, matrices assembled once) in the
two configurations its elastodynamics example documents (HRZ-lumped mass with a direct solver, and
the reciprocal-mass-matrix algorithm with ``fast_rmm``) on a 2D plane-strain block of P2 (Q2) elements with
the skin's material and about the DOF count of the ``dynamic`` preset mesh (11266), for two step
counts; the difference of the wall times divided by the difference of the step counts is its cost
per step (setup and output excluded). Then it times our loop on the dynamic preset for comparison.
"""
from __future__ import annotations

import argparse
import subprocess
import time
from pathlib import Path

HERE = Path(__file__).parent


VARIANTS = {
    "lumped HRZ mass + direct solver": "ls_name='lsd', mass_lumping='hrz'",
    "reciprocal mass matrix (fast_rmm)": "ls_name='lsrmm', mass_lumping='row_sum', mass_beta=0.5, fast_rmm=True",
}


def sfepy_wall(python: str, n_steps: int, dt: float, shape, out: Path, variant: str) -> float:
    L, d = 8e-3, 1.6e-3
    cl = ((1.142857e5 + 2 * 2.857143e4) / 1100.0) ** 0.5   # plane strain, E = 80 kPa, nu = 0.4
    ct1 = n_steps * dt * cl / L
    opts = (f"E=8e4, nu=0.4, rho=1100.0, dims=({L}, {d}), shape={tuple(shape)}, dt={dt}, ct1={ct1}, "
            f"tss_name='tscd', {variant}, save_times=1, output_dir='{out}'")
    t = time.perf_counter()
    subprocess.run([python, "-m", "sfepy.scripts.simple", str(HERE / "sfepy_p2_elastodynamic.py"), "-d", opts],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sfepy-python", required=True)
    ap.add_argument("--steps", type=int, nargs=2, default=(100, 600))
    ap.add_argument("--out", default="/tmp/ridgedyn-sfepy-bench")
    a = ap.parse_args()
    shape = (105, 14)                      # Q2: (2*105-1) * (2*14-1) nodes * 2 = 11286 DOFs
    ndof = (2 * shape[0] - 1) * (2 * shape[1] - 1) * 2
    dt = 1e-6
    costs = {}
    for name, variant in VARIANTS.items():
        w0 = sfepy_wall(a.sfepy_python, a.steps[0], dt, shape, Path(a.out), variant)
        w1 = sfepy_wall(a.sfepy_python, a.steps[1], dt, shape, Path(a.out), variant)
        costs[name] = (w1 - w0) / (a.steps[1] - a.steps[0])
        print(f"sfepy ts.central_difference, {name}, P2 (Q2) {ndof} DOFs: {costs[name] * 1e6:.1f} us/step "
              f"(walls {w0:.1f} s / {w1:.1f} s for {a.steps[0]} / {a.steps[1]} steps)")
    per_step = min(costs.values())
    from bench_dynamics import step_speed
    r = step_speed("dynamic", 3, 100)
    print(f"ridgedyn (scan driver, contact + sampling), {r['ndof']} DOFs: {r['us_per_step']:.1f} us/step")
    print(f"ridgedyn is {per_step * 1e6 / r['us_per_step']:.1f}x faster per step than the faster sfepy variant "
          f"(target >= 5x)")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_sfepy", "Against sfepy")
