"""Cost of the fingertip's contact band with the explicit solver, side by side with today's ``dynamic`` preset.

For each preset: mesh size, contact nodes, the stable step (with and without Rayleigh damping for the
fingertip), and the wall time per explicit step, from two runs of different length (the difference
removes set-up and compilation). Prints the ratios and the extrapolated cost of 0.25 s of sliding.

Run: ``python benchmarks/bench_fingertip_mesh.py [--n-ridges 20] [--samples 4 12]``.
"""
from __future__ import annotations

import argparse
import time

import ridgedyn

ridgedyn.enable_x64()  # the explicit dynamics needs 64-bit JAX


def step_time(preset: str, n_ridges: int, samples: tuple[int, int]) -> dict:
    from ridgedyn.config import load_config
    from ridgedyn.solvers.explicit.setup import build_setup
    from ridgedyn.solvers.run import run_dynamic

    res = []
    for n in samples:
        cfg = load_config(preset=preset, overrides={"geometry.n_ridges": n_ridges, "dynamic.chunk_samples": 2,
                                                    "dynamic.solver": "explicit"})
        cfg = cfg.replace(**{"dynamic.duration": n / cfg.dynamic.sample_rate})
        s = build_setup(cfg)
        t0 = time.perf_counter()
        run_dynamic(cfg, progress=False, setup=s)
        res.append((s.n_sub * s.n_samples, time.perf_counter() - t0))
    (n1, t1), (n2, t2) = res
    per = (t2 - t1) / (n2 - n1)
    return dict(preset=preset, ndof=int(s.model.fe.ndof), contact_nodes=int(s.contact_dofs.shape[0]),
                dt_stable=s.dt_stable, dt=s.dt, per_step=per, steps_025=0.25 / s.dt, wall_025=0.25 / s.dt * per)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n-ridges", type=int, default=20)
    p.add_argument("--samples", type=int, nargs=2, default=(4, 12))
    a = p.parse_args(argv)
    from ridgedyn.config import load_config
    from ridgedyn.solvers.explicit.setup import build_setup

    rows = [step_time(name, a.n_ridges, tuple(a.samples)) for name in ("dynamic", "fingertip")]
    rayleigh = build_setup(load_config(preset="fingertip", overrides={"geometry.n_ridges": a.n_ridges,
                                                                      "dynamic.solver": "explicit",
                                                                      "dynamic.damping_ratio": 0.05}))
    for r in rows:
        print(f"{r['preset']:10s} DOFs {r['ndof']:7d}  contact nodes {r['contact_nodes']:5d}  dt_stable {r['dt_stable']:.3e} s  "
              f"dt {r['dt']:.3e} s  {r['per_step'] * 1e3:.3f} ms/step  0.25 s: {r['steps_025']:.3g} steps, "
              f"{r['wall_025']:.3g} s")
    d, f = rows
    print(f"fingertip / dynamic: DOFs {f['ndof'] / d['ndof']:.2f}x, dt {d['dt'] / f['dt']:.1f}x smaller, "
          f"per step {f['per_step'] / d['per_step']:.2f}x, 0.25 s {f['wall_025'] / d['wall_025']:.0f}x")
    print(f"fingertip with Rayleigh 5 % at 100 Hz / 20 kHz: dt_stable {rayleigh.dt_stable:.3e} s "
          f"({f['dt_stable'] / rayleigh.dt_stable:.1f}x smaller)")
    return 0


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_fingertip_mesh", "The fingertip's contact mesh")
