"""Benchmark of the explicit dynamic solver (issue 4 performance targets).

Prints, on this machine:

1. steps per second of our jitted loop (contact corrector and 20 kHz sampling
   included) with the ``scan`` and the ``diffrax`` drivers, side by side with a
   bare scipy-CSR central-difference loop on the same K (one ``K @ u`` per step:
   the memory-bound reference), on the ``dynamic`` preset (the default of
   ``ridgedyn dynamic``: flat-topped ridges, surface contact), on ``dynamic_sharp``
   (sharp apexes, tip contact, same mesh size) and on the thesis default mesh; best of ``--repeat``
   interleaved repetitions (the machine is shared);
2. the wall time of 0.25 s of sliding at 20 mm/s with ``run_dynamic`` on the
   dynamic preset (compile time separately);
3. ``run_batch`` (jax.vmap over friction coefficients) against the same runs one by one.

Run: python benchmarks/bench_dynamics.py [--quick] [--repeat 3] [--skip-long]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from ridgedyn.config import load_config
from ridgedyn.solvers.run import build_setup, make_runner, run_batch, run_dynamic
from ridgedyn.fem.model import build_model

import ridgedyn  # noqa: E402

ridgedyn.enable_x64()  # the explicit dynamics needs 64-bit JAX


def scipy_loop(K, minv, dt, n):
    """Bare central difference: v += dt M^-1 (-K u); u += dt v (one CSR product per step)."""
    u = np.random.default_rng(0).standard_normal(K.shape[0]) * 1e-9
    v = np.zeros_like(u)
    t = time.perf_counter()
    for _ in range(n):
        v += dt * minv * (-(K @ u))
        u += dt * v
    return (time.perf_counter() - t) / n


def ours(setup, runner, S, st):
    t = time.perf_counter()
    st, out = runner(st)
    st.u.block_until_ready()
    return (time.perf_counter() - t) / (S * setup.n_sub), st


def step_speed(preset: str, repeat: int, samples: int):
    cfg = load_config(preset=preset, overrides={"dynamic.solver": "explicit", "dynamic.duration": 1.0,
                                                  "dynamic.chunk_samples": samples,
                                                  "friction.mu_static": 0.4})
    model = build_model(cfg)
    res = {}
    setups = {}
    for drv in ("scan", "diffrax"):
        c = cfg.replace(**{"dynamic.driver": drv})
        su = build_setup(c, model)
        runner, S = make_runner(su)
        st = su.system.initial_state()
        t = time.perf_counter()
        st = runner(st)[0]
        st.u.block_until_ready()
        res[f"compile_{drv}_s"] = time.perf_counter() - t
        setups[drv] = (su, runner, S, st)
    su = setups["scan"][0]
    K = model.fe.K.tocsr()
    minv = np.zeros(K.shape[0])
    minv[model.free] = 1.0 / model.fe.M_lumped[model.free]
    n_ref = samples * su.n_sub
    best = {"scan": np.inf, "diffrax": np.inf, "scipy": np.inf}
    for _ in range(repeat):
        for drv in ("scan", "diffrax"):
            s, runner, S, st = setups[drv]
            dt_step, st = ours(s, runner, S, st)
            setups[drv] = (s, runner, S, st)
            best[drv] = min(best[drv], dt_step)
        best["scipy"] = min(best["scipy"], scipy_loop(K, minv, su.dt, n_ref))
    res.update(ndof=int(model.fe.ndof), nnz=int(K.nnz), nel=int(model.fe.basis.nelems),
               element_types=int(su.system.K.Ke.shape[0]), contact_nodes=int(su.contact_dofs.shape[0]),
               dt_stable_undamped=2.0 / su.omega_max, dt_stable=su.dt_stable, dt=su.dt,
               us_per_step=best["scan"] * 1e6, us_per_step_diffrax=best["diffrax"] * 1e6,
               us_per_step_scipy=best["scipy"] * 1e6)
    res["ratio_vs_scipy"] = best["scipy"] / best["scan"]
    res["diffrax_overhead"] = best["diffrax"] / best["scan"]
    return res


def long_run():
    sliding = 0.25
    cfg0 = load_config(preset="dynamic", overrides={"dynamic.solver": "explicit"})
    duration = cfg0.loading.ramp_time + cfg0.scan.ramp_time + sliding
    cfg = cfg0.replace(**{"dynamic.duration": duration})
    t = time.perf_counter()
    model = build_model(cfg)
    su = build_setup(cfg, model)
    t_setup = time.perf_counter() - t
    t = time.perf_counter()
    ds = run_dynamic(cfg, setup=su, progress=False)
    wall = time.perf_counter() - t
    return dict(duration=duration, steps=int(ds.attrs["steps"]), setup_s=t_setup, run_s=wall,
                steps_per_s=ds.attrs["steps"] / wall, dt=su.dt)


def batch_speedup(n: int = 4, duration: float = 0.01):
    base = {"dynamic.solver": "explicit", "dynamic.duration": duration}
    mus = np.linspace(0.25, 0.5, n)
    cfgs = [load_config(preset="dynamic", overrides={**base, "friction.mu_static": float(m)}) for m in mus]
    model = build_model(cfgs[0])
    run_batch(cfgs, model=model)                        # compile
    [run_dynamic(c, model=model, progress=False) for c in cfgs[:1]]
    t = time.perf_counter()
    run_batch(cfgs, model=model)
    tb = time.perf_counter() - t
    t = time.perf_counter()
    for c in cfgs:
        run_dynamic(c, model=model, progress=False)
    ts = time.perf_counter() - t
    return dict(n=n, batch_s=tb, serial_s=ts, speedup=ts / tb)


def mass_scaling_speedup(target: float = 0.8e-6, duration: float = 0.01):
    """Thesis mesh (refined tips), same run with and without selective mass scaling to ``target``."""
    cfg = load_config(preset="thesis", overrides={"dynamic.solver": "explicit", "dynamic.duration": duration,
                                                  "friction.mu_static": 0.4})
    model = build_model(cfg)
    res = {}
    for name, c in (("plain", cfg), ("scaled", cfg.replace(**{"dynamic.mass_scaling_dt": target}))):
        t = time.perf_counter()
        su = build_setup(c, model)
        t_setup = time.perf_counter() - t
        t = time.perf_counter()
        ds = run_dynamic(c, setup=su, model=model, progress=False)
        res[name] = dict(setup_s=t_setup, run_s=time.perf_counter() - t, steps=int(ds.attrs["steps"]), dt=su.dt,
                         added=su.mass_scaling.added_mass_fraction if su.mass_scaling else 0.0)
    res["speedup"] = res["plain"]["run_s"] / res["scaled"]["run_s"]
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--samples", type=int, default=100, help="samples per timed chunk")
    ap.add_argument("--quick", action="store_true", help="dynamic preset only, no long run, no batch")
    ap.add_argument("--skip-long", action="store_true")
    a = ap.parse_args()
    presets = ["dynamic"] if a.quick else ["dynamic", "dynamic_sharp", "thesis"]
    print("== steps per second (contact + 20 kHz sampling included; best of %d) ==" % a.repeat)
    for p in presets:
        r = step_speed(p, a.repeat, a.samples)
        print(f"[{p}] ndof {r['ndof']}, K nnz {r['nnz']}, {r['nel']} elements in {r['element_types']} distinct "
              f"matrices, {r['contact_nodes']} contact nodes")
        print(f"[{p}] stable dt {r['dt_stable_undamped'] * 1e6:.3f} us undamped, {r['dt_stable'] * 1e6:.3f} us with "
              f"Rayleigh damping; dt used {r['dt'] * 1e6:.4f} us")
        print(f"[{p}] ours (scan)   : {r['us_per_step']:8.1f} us/step  {1e6 / r['us_per_step']:8.0f} steps/s")
        print(f"[{p}] ours (diffrax): {r['us_per_step_diffrax']:8.1f} us/step  "
              f"{1e6 / r['us_per_step_diffrax']:8.0f} steps/s  ({r['diffrax_overhead']:.2f}x the scan driver)")
        print(f"[{p}] scipy CSR bare: {r['us_per_step_scipy']:8.1f} us/step  {1e6 / r['us_per_step_scipy']:8.0f} steps/s")
        print(f"[{p}] ours / scipy speed ratio: {r['ratio_vs_scipy']:.2f} (target >= 0.75)")
        print(f"[{p}] compile: scan {r['compile_scan_s']:.1f} s, diffrax {r['compile_diffrax_s']:.1f} s")
    if not (a.quick or a.skip_long):
        print("== 0.25 s of sliding at 20 mm/s, dynamic preset (default material) ==")
        r = long_run()
        print(f"duration {r['duration']:.3f} s simulated, {r['steps']} steps at dt {r['dt'] * 1e6:.4f} us: setup "
              f"{r['setup_s']:.1f} s, run_dynamic {r['run_s']:.1f} s wall incl. compile ({r['steps_per_s']:.0f} "
              f"steps/s) (target <= 60 s)")
    if not a.quick:
        print("== selective mass scaling, thesis mesh, 10 ms (dynamic.mass_scaling_dt = 0.8 us) ==")
        r = mass_scaling_speedup()
        for k in ("plain", "scaled"):
            q = r[k]
            print(f"{k:6s}: dt {q['dt'] * 1e6:.4f} us, {q['steps']} steps, added mass {100 * q['added']:.2f} %, "
                  f"setup {q['setup_s']:.2f} s, run {q['run_s']:.1f} s wall incl. compile")
        print(f"speed-up {r['speedup']:.2f}x (band-power cost: see the slow mass-scaling study)")
        print("== run_batch (jax.vmap) vs one by one, dynamic preset, 10 ms each ==")
        r = batch_speedup()
        print(f"{r['n']} configs: batch {r['batch_s']:.2f} s, one by one {r['serial_s']:.2f} s, "
              f"speed-up {r['speedup']:.2f}x")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_dynamics", "Explicit dynamics")
