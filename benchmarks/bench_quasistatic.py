"""Benchmark of the quasi-static cascade: prints figures (no assertions).

Usage: ``python benchmarks/bench_quasistatic.py [--full-iterations N]``

1. The default thesis run (20 ridges, 200 iterations) end to end, split into
   meshing + assembly, condensation (one sparse factorisation) and stepping.
2. Per-iteration cost of the condensed backend (dense (40, 40) solve) and of
   the full backend (sparse factorisation of the whole K with springs, as the
   thesis's COMSOL loop), side by side on the same states.
3. Their agreement on those states, and the event-driven run's time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--full-iterations", type=int, default=10, help="iterations timed with the full backend")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    import quasistatic as qs
    from ridgedyn.config import Config
    from ridgedyn.fem.model import build_model
    from quasistatic.cascade import tip_states
    t_import = time.perf_counter() - t0

    cfg = Config()
    t = time.perf_counter()
    model = build_model(cfg)
    t_model = time.perf_counter() - t
    t = time.perf_counter()
    sysc = qs.tip_system(cfg, model)
    t_cond = time.perf_counter() - t
    t = time.perf_counter()
    h = qs.simulate(cfg, model, sysc)
    t_step = time.perf_counter() - t
    t = time.perf_counter()
    ds = qs.to_dataset(h, cfg, model.tip_x)
    s = qs.summary(ds)
    t_post = time.perf_counter() - t
    print(f"default thesis run: {model.fe.ndof} DOFs, {h.u.shape[1]} ridges, {h.u.shape[0]} iterations")
    print(f"  import {t_import:.2f} s | mesh+assembly {t_model:.3f} s | condensation {t_cond:.3f} s | "
          f"stepping {t_step:.4f} s | dataset+summary {t_post:.3f} s")
    print(f"  solver time after import (mesh+assembly+condensation+stepping): {t_model + t_cond + t_step:.3f} s; "
          f"cascade alone (condensation+stepping): {t_cond + t_step:.3f} s")
    print(f"  lambda {s['slip_wavelength']*1e6:.3f} um, spread {s['slip_wavelength_spread']*1e6:.3f} um, "
          f"transition {s['transition_distance']*1e6:.2f} um, sum Fn {s['sum_normal_force_initial']:.4f} N")

    # per-iteration cost on the same states
    sysf = qs.build_tip_system(model, "full", "spring", cfg.quasistatic.spring_stiffness)
    dv, contact = qs.tip_indentation(cfg, model)
    rows = np.linspace(1, h.u.shape[0] - 1, args.full_iterations).astype(int)
    states = [(np.column_stack([h.disp_u[i], -dv]), tip_states(~h.slipped[i], contact)) for i in rows]
    reps = 50
    t = time.perf_counter()
    for _ in range(reps):
        outc = [sysc.solve(tg, st) for tg, st in states]
    per_c = (time.perf_counter() - t) / (reps * len(states))
    t = time.perf_counter()
    outf = [sysf.solve(tg, st) for tg, st in states]
    per_f = (time.perf_counter() - t) / len(states)
    scale = np.abs(h.fy).max()
    err = max(np.abs(a[1] - b[1]).max() for a, b in zip(outc, outf)) / scale
    print(f"per iteration: condensed {per_c*1e6:.1f} us, full {per_f*1e3:.1f} ms -> ratio {per_f/per_c:.0f}x "
          f"({len(states)} states); max force difference {err:.1e} of max |Fn|")

    t = time.perf_counter()
    he = qs.simulate(cfg.replace(**{"quasistatic.method": "event"}), model, sysc)
    t_ev = time.perf_counter() - t
    se = qs.summary(qs.to_dataset(he, cfg.replace(**{"quasistatic.method": "event"}), model.tip_x))
    print(f"event-driven over 80 um: {he.u.shape[0]} solves in {t_ev:.3f} s; lambda {se['slip_wavelength']*1e6:.3f} um, "
          f"pattern period {se['slip_pattern_period']*1e6:.3f} um")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_quasistatic", "Quasi-static cascade")
