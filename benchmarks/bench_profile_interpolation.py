"""The surface profile's interpolation in the modal step: the C1 cubic Hermite table against the linear one.

A linearly interpolated table has a corner at every sample; a node pressed onto one stalls the modal contact
solve's Newton iteration (docs/theory/modal.md). For each case, the step is compiled into one loop of
``--steps`` steps twice, once with :meth:`ridgedyn.physics.surfaces.Surface.height` (cubic Hermite with
Catmull-Rom tangents) and once with the linear interpolation it replaced (:func:`linear_height`), both from one
state reached with the shipped profile. Printed per case: the Newton iterations a step, the steps that reach
``dynamic.modal_max_iter``, the largest residual over the load, and the cost of a step (best and median of
``--rounds`` loops each, the two interleaved), with their ratio.

Cases as in ``profile_modal_step.py``: ``default``, ``section`` (the main job's dynamic stage) and ``fingertip``
(run to ``--until`` s first; a fifth of the steps).

Run: python benchmarks/bench_profile_interpolation.py [--case default|section|fingertip|all] [--steps 2000]
"""
from __future__ import annotations

import argparse
import time
from unittest import mock

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import bench_modal
import profile_modal_step
from ridgedyn.physics.surfaces import Surface


def linear_height(self, xi):
    """The profile as it was interpolated before the C1 table: linearly between samples (periodic or clamped)."""
    s = (jnp.asarray(xi) - self.x0) / self.dx
    n = self.z.shape[0]
    if self.periodic:
        s = jnp.mod(s, n)
        i = jnp.clip(jnp.floor(s).astype(jnp.int32), 0, n - 1)
        return (1 - (s - i)) * self.z[i] + (s - i) * self.z[(i + 1) % n]
    s = jnp.clip(s, 0.0, n - 1.0)
    i = jnp.clip(jnp.floor(s).astype(jnp.int32), 0, n - 2)
    return (1 - (s - i)) * self.z[i] + (s - i) * self.z[i + 1]


def loops(system, state, steps: int):
    """``{name: (timed loop, record loop)}`` for the two profiles: the loop of ``steps`` steps, and a scan that
    records each step's Newton iterations, residual and total normal force."""
    def step_loop():
        return eqx.filter_jit(lambda m, s: jax.lax.fori_loop(0, steps, lambda i, s: m.step(s), s)).lower(system, state).compile()

    def record_loop():
        def body(c, _):
            s = c_system.step(c)
            return s, (s.iters % 1000, s.resid, jnp.sum(s.fn))
        c_system = system
        return jax.jit(lambda s: jax.lax.scan(body, s, None, length=steps)).lower(state).compile()

    out = {"C1": (step_loop(), record_loop())}
    jax.clear_caches()   # the patched profile must trace afresh
    with mock.patch.object(Surface, "height", linear_height):
        out["linear"] = (step_loop(), record_loop())
    jax.clear_caches()
    return out


def compare(title: str, su, state, steps: int, rounds: int) -> None:
    system = su.system
    compiled = loops(system, state, steps)
    print(f"\n{title}: {steps} steps a loop, dt {su.dt:.3g} s")
    times = {k: [] for k in compiled}
    for _ in range(rounds):
        for k, (loop, _) in compiled.items():
            times[k].append(bench_modal._per_step(loop, (system, state), steps))
    for k, (_, record) in compiled.items():
        it, res, fn = (np.asarray(a) for a in record(state)[1])
        print(f"  {k:6s}: {np.mean(it):.2f} Newton iterations a step, {int(np.sum(it >= system.max_iter))} of {steps} "
              f"steps at dynamic.modal_max_iter = {system.max_iter}, largest residual / load "
              f"{np.max(res / np.maximum(fn, 1e-30)):.2g}; a step {min(times[k]) * 1e6:.1f} us best, "
              f"{np.median(times[k]) * 1e6:.1f} us median")
    print(f"  linear / C1: {min(times['linear']) / min(times['C1']):.2f}x best, "
          f"{np.median(times['linear']) / np.median(times['C1']):.2f}x median")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("default", "section", "fingertip", "all"), default="all")
    ap.add_argument("--steps", type=int, default=2000, help="steps of each loop (default 2000; the fingertip a fifth)")
    ap.add_argument("--rounds", type=int, default=7, help="timed loops of each profile, interleaved (default 7)")
    ap.add_argument("--until", type=float, default=0.03, help="fingertip: simulated s before the loops (default 0.03)")
    a = ap.parse_args()
    print(f"# bench_profile_interpolation on {jax.local_device_count()} CPU device(s), "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    if a.case in ("default", "all"):
        compare("default mesh, steady sliding", *profile_modal_step.default_state(), a.steps, a.rounds)
    if a.case in ("section", "all"):
        compare("the main job's section (fingertip_section), steady sliding", *profile_modal_step.section_state(),
                a.steps, a.rounds)
    if a.case in ("fingertip", "all"):
        compare(f"fingertip preset at {a.until * 1e3:g} ms", *profile_modal_step.fingertip_state(a.until),
                max(1, a.steps // 10), max(3, a.rounds - 2))


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_profile_interpolation", "The profile's interpolation in the modal step")
