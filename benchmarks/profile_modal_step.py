"""What one modal step runs, thunk by thunk: XLA's CPU operations attributed to the solver's source lines.

For a steady state of a case, the modal step is compiled into one loop of ``--steps`` steps (the system an
argument, as in the chunk runner), timed untraced (best of three), then run once under ``jax.profiler``; each
XLA thunk is attributed to the Python line it was traced from (``benchmarks/_thunks.py``). Printed per step:
the untraced time; the thunks and traced time by kind (matrix products, fused element-wise loops,
reductions, copies); by function; and the largest lines. Tracing adds a little to every thunk, so the counts
are exact and the times a profile.

Cases: ``default`` (the ``dynamic`` preset on the random surface at 20 mm/s, as ``bench_modal.py``, past
its ramps), ``section`` (the ``fingertip_section`` preset, the main job's dynamic stage, past its ramps) and
``fingertip`` (the preset, run chunk by chunk to ``--until`` s first).

Run: python benchmarks/profile_modal_step.py [--case default|section|fingertip|all] [--steps 1000] [--until 0.03]
"""
from __future__ import annotations

import argparse
import collections
import dataclasses
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import _thunks
import bench_modal
from ridgedyn.config import load_config
from ridgedyn.solvers.modal import slots
from ridgedyn.solvers.run import build_any_setup, make_runner


def default_state(solver: str = "modal"):
    """The default mesh's system of ``solver`` and a state in steady sliding (``bench_modal.steady``)."""
    cfg = load_config(preset="dynamic", overrides={**bench_modal.DEFAULT, "dynamic.duration": 1.0,
                                                   "dynamic.chunk_samples": 40, "dynamic.solver": solver})
    su, _, _, st = bench_modal.steady(cfg)
    return su, st


def section_state():
    """The ``fingertip_section`` preset's (the main job's dynamic stage) modal system and a state in steady sliding."""
    cfg = load_config(preset="fingertip_section", overrides={"dynamic.solver": "modal", "dynamic.duration": 1.0})
    su, _, _, st = bench_modal.steady(cfg)
    return su, st


def fingertip_state(until: float):
    """The ``fingertip`` preset's modal system and its state at ``until`` s (slots grown as a run grows them)."""
    cfg = load_config(preset="fingertip", overrides={"dynamic.solver": "modal", "dynamic.duration": 1.0,
                                                     "dynamic.chunk_samples": 50})
    su = build_any_setup(cfg)
    runner, S = make_runner(su)
    st, t = su.system.initial_state(), 0.0
    while t < until - 1e-12:
        before = st
        st, _ = runner(st)
        jax.block_until_ready(st)
        if slots.outgrown(su.system, st):
            grown, st = slots.grow(su.system, before)
            su = dataclasses.replace(su, system=grown)
            runner, S = make_runner(su)
            continue
        bench_modal.healthy(su, st)
        t += S * su.sample_period
    return su, st


CASES = ("default", "section", "fingertip")


def states(case: str, until: float):
    """``(label, setup, state, fingertip)`` for each case named by ``case`` (one of :data:`CASES`, or "all"): the
    steady states above, the fingertip's at ``until`` s (``fingertip`` True for it: callers run it fewer steps)."""
    if case in ("default", "all"):
        yield ("default mesh, steady sliding", *default_state(), False)
    if case in ("section", "all"):
        yield ("the main job's section (fingertip_section), steady sliding", *section_state(), False)
    if case in ("fingertip", "all"):
        yield (f"fingertip preset at {until * 1e3:g} ms", *fingertip_state(until), True)


def step_loop(system, state, steps: int):
    """The step compiled into one loop of ``steps`` steps, the system's arrays an argument; and those arguments."""
    arrays, static = eqx.partition(system, eqx.is_array)
    loop = jax.jit(lambda a, s: jax.lax.fori_loop(0, steps, lambda i, s: eqx.combine(a, static).step(s), s))
    return loop.lower(arrays, state).compile(), (arrays, state)


def by_function(by_line: dict) -> dict:
    """An :func:`_thunks.attribute` line table summed by file and function."""
    out = collections.defaultdict(lambda: [0.0, 0.0])
    for key, (n, t) in by_line.items():
        fkey = key if key.startswith("(") else f"{key.split(':')[0]} {key.split(' ', 1)[1]}"
        out[fkey][0] += n
        out[fkey][1] += t
    return {k: tuple(v) for k, v in out.items()}


def dispatch_floor(trips: int = 20000, width: int = 200):
    """Untraced seconds per thunk of a loop whose trips each run a chain of small dependent reductions over a
    (``width``,) vector (nothing to compute, so what a thunk costs to run at all), and the thunks a trip."""
    def body(_, x):
        for _ in range(8):
            x = x * 0.5 + jnp.max(jnp.abs(x)) * 1e-3
        return x

    loop = jax.jit(lambda x: jax.lax.fori_loop(0, trips, body, x)).lower(jnp.ones(width)).compile()
    x = jnp.ones(width)
    jax.block_until_ready(loop(x))
    best = min(bench_modal._per_step(loop, (x,), trips) for _ in range(3))
    _, by_kind = _thunks.profile(loop, (x,), trips)
    n = sum(c for c, _ in by_kind.values())
    return best / n, n


def report(label: str, su, state, steps: int, top: int, per_thunk: float):
    loop, args = step_loop(su.system, state, steps)
    jax.block_until_ready(loop(*args))
    wall = [bench_modal._per_step(loop, args, steps) for _ in range(3)]
    by_line, by_kind = _thunks.profile(loop, args, steps)
    traced = sum(t for _, t in by_kind.values())
    n = sum(c for c, _ in by_kind.values())
    held = f", {su.system.slots} contact slots" if su.system.slotted else ""
    print(f"\n## {label}: {su.basis.n_modes} modes, {su.candidates.size} candidates{held}, dt {su.dt:.3g} s\n")
    print(f"untraced: {min(wall) * 1e6:.0f} us a step (best of 3 loops of {steps} steps; median "
          f"{np.median(wall) * 1e6:.0f}); traced: {n:.0f} thunks, {traced * 1e6:.0f} us a step "
          f"({traced / min(wall):.2f}x the untraced time). At {per_thunk * 1e6:.2f} us a thunk (the floor above) "
          f"its {n:.0f} thunks alone would take {n * per_thunk * 1e6:.0f} us\n")
    print("\n".join(_thunks.table(by_kind, 12, "kind")) + "\n")
    print("\n".join(_thunks.table(by_function(by_line), top, "function")) + "\n")
    print("\n".join(_thunks.table(by_line, top, "line")))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=CASES + ("all",), default="all")
    ap.add_argument("--steps", type=int, default=1000, help="steps of the compiled loop (default 1000)")
    ap.add_argument("--until", type=float, default=0.03, help="fingertip: simulated s before the profile (default 0.03)")
    ap.add_argument("--top", type=int, default=20, help="rows of the function and line tables (default 20)")
    a = ap.parse_args()
    print(f"# profile_modal_step on {jax.local_device_count()} CPU device(s), {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    per_thunk, n = dispatch_floor()
    print(f"\nthe floor of a thunk: {per_thunk * 1e6:.2f} us each, untraced (a loop whose trips run {n:.0f} thunks of "
          "small dependent reductions over 200 numbers)")
    for label, su, st, fingertip in states(a.case, a.until):
        report(label, su, st, max(1, a.steps // 5) if fingertip else a.steps, a.top, per_thunk)


if __name__ == "__main__":
    import _report

    _report.run(main, "profile_modal_step", "What one modal step runs, thunk by thunk")
