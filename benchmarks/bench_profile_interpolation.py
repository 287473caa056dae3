"""The surface profile's interpolation in the modal and explicit steps: the C1 cubic Hermite table against the linear one.

A linearly interpolated table has a corner at every sample; a node pressed onto one stalls the modal contact
solve's Newton iteration (docs/theory/modal.md). For each case, the step is compiled into one loop of
``--steps`` steps twice, once with :meth:`ridgedyn.physics.surfaces.Surface.height` (cubic Hermite with
Catmull-Rom tangents) and once with the linear interpolation it replaced
(:func:`ridgedyn.physics.surfaces.linear_height`), both from one
state reached with the shipped profile. Printed per case: the Newton iterations a step, the steps that reach
``dynamic.modal_max_iter``, the largest residual over the load, and the cost of a step (best and median of
``--rounds`` loops each, the two interleaved), with their ratio.

Cases as in ``profile_modal_step.py``: ``default``, ``section`` (the main job's dynamic stage) and ``fingertip``
(run to ``--until`` s first; a tenth of the steps, two rounds fewer); and ``explicit``, the explicit solver's step
on the default mesh in steady sliding (it reads the profile at every contact node each step, with no Newton
iteration to save: the case a cheaper or dearer read shows in full).

Run: python benchmarks/bench_profile_interpolation.py [--case default|section|fingertip|explicit|all] [--steps 2000]
"""
from __future__ import annotations

import argparse
import time
from unittest import mock

import jax
import jax.numpy as jnp
import numpy as np

import bench_modal
import profile_modal_step
from ridgedyn.physics.surfaces import Surface, linear_height


def loops(system, state, steps: int):
    """``{name: (timed loop, its arguments, record loop)}`` for the two profiles: the step loop of
    ``profile_modal_step.step_loop``, and a scan that records each step's Newton iterations, residual and total
    normal force."""
    def record_loop():
        if not hasattr(state, "iters"):       # the explicit step: no contact iteration to record
            return None

        def body(c, _):
            s = system.step(c)
            return s, (s.iters % 1000, s.resid, jnp.sum(s.fn))
        return jax.jit(lambda s: jax.lax.scan(body, s, None, length=steps)).lower(state).compile()

    out = {"C1": (*profile_modal_step.step_loop(system, state, steps), record_loop())}
    jax.clear_caches()   # the patched profile must trace afresh
    with mock.patch.object(Surface, "height", linear_height):
        out["linear"] = (*profile_modal_step.step_loop(system, state, steps), record_loop())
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
    for k, (_, _, record) in compiled.items():
        cost = f"a step {min(times[k]) * 1e6:.1f} us best, {np.median(times[k]) * 1e6:.1f} us median"
        if record is None:
            print(f"  {k:6s}: {cost}")
            continue
        it, res, fn = (np.asarray(a) for a in record(state)[1])
        print(f"  {k:6s}: {np.mean(it):.2f} Newton iterations a step, {int(np.sum(it >= system.max_iter))} of {steps} "
              f"steps at dynamic.modal_max_iter = {system.max_iter}, largest residual / load "
              f"{np.max(res / np.maximum(fn, 1e-30)):.2g}; {cost}")
    print(f"  linear / C1: {min(times['linear']) / min(times['C1']):.2f}x best, "
          f"{np.median(times['linear']) / np.median(times['C1']):.2f}x median")


def cases(case: str, until: float):
    """``profile_modal_step.states`` of ``case``, and the explicit step's for ``explicit`` or ``all``."""
    if case != "explicit":
        yield from profile_modal_step.states(case, until)
    if case in ("explicit", "all"):
        yield ("default mesh, explicit solver, steady sliding", *profile_modal_step.default_state("explicit"), False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=profile_modal_step.CASES + ("explicit", "all"), default="all")
    ap.add_argument("--steps", type=int, default=2000, help="steps of each loop (default 2000; the fingertip a tenth)")
    ap.add_argument("--rounds", type=int, default=7, help="timed loops of each profile, interleaved (default 7)")
    ap.add_argument("--until", type=float, default=0.03, help="fingertip: simulated s before the loops (default 0.03)")
    a = ap.parse_args()
    print(f"# bench_profile_interpolation on {jax.local_device_count()} CPU device(s), "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for label, su, st, fingertip in cases(a.case, a.until):
        compare(label, su, st, *((max(1, a.steps // 10), max(3, a.rounds - 2)) if fingertip else (a.steps, a.rounds)))

if __name__ == "__main__":
    import _report

    _report.run(main, "bench_profile_interpolation", "The profile's interpolation in the modal and explicit steps")
