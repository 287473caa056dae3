"""The surface profile's interpolation in the modal step: how the C1 table is read, and the linear table it replaced.

A linearly interpolated table has a corner at every sample; a node pressed onto one stalls the modal contact
solve's Newton iteration (docs/theory/modal.md). The C1 table (cubic Hermite with Catmull-Rom tangents) is read
either from each piece's cubic (:attr:`ridgedyn.physics.surfaces.Surface.coef`, one gathered row: the shipped
:meth:`~ridgedyn.physics.surfaces.Surface.height`) or from its four samples
(:func:`ridgedyn.physics.surfaces.hermite_height`, the same interpolant to round-off). For each case, the step is
compiled into one loop of ``--steps`` steps with each profile (:data:`PROFILES`), all from one state reached with
the shipped profile. Printed per case and profile: the Newton iterations a step, the steps that reach
``dynamic.modal_max_iter``, the largest residual over the load, and the cost of a step (best and median of
``--rounds`` loops each, all interleaved), with the ratios to the shipped profile.

Cases as in ``profile_modal_step.py``: ``default``, ``section`` (the main job's dynamic stage) and ``fingertip``
(run to ``--until`` s first; a tenth of the steps, two rounds fewer).

Run: python benchmarks/bench_profile_interpolation.py [--case default|section|fingertip|all] [--steps 2000]
"""
from __future__ import annotations

import argparse
import contextlib
import time
from unittest import mock

import jax
import jax.numpy as jnp
import numpy as np

import bench_modal
import profile_modal_step
from ridgedyn.physics.surfaces import Surface, hermite_height, linear_height

#: ``{name: replacement of Surface.height, or None for the shipped one}``; the first is the reference of the ratios
PROFILES = {"C1, cubics": None, "C1, four samples": hermite_height, "linear": linear_height}


def loops(system, state, steps: int):
    """``{name: (timed loop, its arguments, record loop)}`` for each profile of :data:`PROFILES`: the step loop of
    ``profile_modal_step.step_loop``, and a scan that records each step's Newton iterations, residual and total
    normal force."""
    def record_loop():
        def body(c, _):
            s = system.step(c)
            return s, (s.iters % 1000, s.resid, jnp.sum(s.fn))
        return jax.jit(lambda s: jax.lax.scan(body, s, None, length=steps)).lower(state).compile()

    out = {}
    for name, height in PROFILES.items():
        jax.clear_caches()   # a patched profile must trace afresh
        with mock.patch.object(Surface, "height", height) if height else contextlib.nullcontext():
            out[name] = (*profile_modal_step.step_loop(system, state, steps), record_loop())
    jax.clear_caches()
    return out


def compare(title: str, su, state, steps: int, rounds: int) -> None:
    system = su.system
    compiled = loops(system, state, steps)
    print(f"\n{title}: {steps} steps a loop, dt {su.dt:.3g} s")
    times = {k: [] for k in compiled}
    for _ in range(rounds):
        for k, (loop, args, _) in compiled.items():
            times[k].append(bench_modal._per_step(loop, args, steps))
    ref = next(iter(PROFILES))
    for k, (_, _, record) in compiled.items():
        it, res, fn = (np.asarray(a) for a in record(state)[1])
        print(f"  {k:16s}: {np.mean(it):.2f} Newton iterations a step, {int(np.sum(it >= system.max_iter))} of {steps} "
              f"steps at dynamic.modal_max_iter = {system.max_iter}, largest residual / load "
              f"{np.max(res / np.maximum(fn, 1e-30)):.2g}; a step {min(times[k]) * 1e6:.1f} us best, "
              f"{np.median(times[k]) * 1e6:.1f} us median")
    for k in list(compiled)[1:]:
        print(f"  {k} / {ref}: {min(times[k]) / min(times[ref]):.2f}x best, "
              f"{np.median(times[k]) / np.median(times[ref]):.2f}x median")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=profile_modal_step.CASES + ("all",), default="all")
    ap.add_argument("--steps", type=int, default=2000, help="steps of each loop (default 2000; the fingertip a tenth)")
    ap.add_argument("--rounds", type=int, default=7, help="timed loops of each profile, interleaved (default 7)")
    ap.add_argument("--until", type=float, default=0.03, help="fingertip: simulated s before the loops (default 0.03)")
    a = ap.parse_args()
    print(f"# bench_profile_interpolation on {jax.local_device_count()} CPU device(s), "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for label, su, st, fingertip in profile_modal_step.states(a.case, a.until):
        compare(label, su, st, *((max(1, a.steps // 10), max(3, a.rounds - 2)) if fingertip else (a.steps, a.rounds)))

if __name__ == "__main__":
    import _report

    _report.run(main, "bench_profile_interpolation", "The profile's interpolation in the modal step")
