"""Benchmark of the modal (reduced-order) solver against the explicit one, side by side in one run.

Prints, on this machine:

1. the default mesh (``dynamic`` preset, 20 ridges, random surface), 0.25 s of sliding at 20 mm/s:
   explicit against modal online time (each loop timed per step after compilation and scaled to
   0.25 s), the modal set-up reported apart for a cold and for a warm mode cache, and their ratio;
   the cold eigen-solve by spectrum slicing against one Lanczos window holding every mode;
2. a mesh whose summits are refined (three passes) so that the contact nodes resolve a 50 um texture
   at 8 nodes per wavelength: explicit on a short window extrapolated to 0.25 s at its measured cost
   per step (a constant-cost loop), against a modal run of the same window, also extrapolated;
3. tables of the modal online cost per step against the number of contact candidates and against the
   cutoff;
4. with ``--refined-profile T``, the modal solver's cost per step on the refined mesh chunk by chunk up
   to ``T`` s: it follows the contact state (about 30 ms a step while nearly every node slides, 90-160 ms
   once some stick), so the window of item 2 is not the cost of a whole run;
5. with ``--fingertip-profile T``, the same profile on the ``fingertip`` preset.

Run: python benchmarks/bench_modal.py [--quick] [--skip-refined] [--skip-default] [--skip-scaling]
     [--refined-window 0.001] [--cache DIR] [--refined-profile T] [--fingertip-profile T]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import ridgedyn
from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.solvers.explicit.setup import contact_dofs, summit_node_spacing
from ridgedyn.solvers.modal import slots
from ridgedyn.solvers.run import build_any_setup, make_runner

ridgedyn.enable_x64()  # both dynamic solvers need 64-bit JAX

DEFAULT = {"surface.kind": "random", "scan.velocity": 0.02, "dynamic.solver": "explicit"}
REFINED = {"mesh.tip_refinement": 3, "mesh.tip_refinement_radius": 400e-6}


class RunFailed(RuntimeError):
    """A timed run's state went bad (a blow-up or an unconverged contact solve): the loop then stops
    stepping, so its time per step would be meaningless."""


def healthy(su, st):
    """Raise :class:`RunFailed` if ``st`` has failed (both solvers freeze a failed state, which then costs nothing)."""
    bad = int(st.bad_step)
    if bad >= 0:
        raise RunFailed(f"{su.config.dynamic.solver} run failed at step {bad} (t = {bad * su.dt:.3g} s)")


def steady(cfg, model=None):
    """Set-up, chunk runner and a state in steady sliding (compiled, past the load and velocity ramps)."""
    su = build_any_setup(cfg, model)
    runner, S = make_runner(su)
    st = su.system.initial_state()
    for _ in range(max(1, int(np.ceil(su.steady_from() / (S * su.sample_period))))):
        st, _ = runner(st)
    jax.block_until_ready(st)
    healthy(su, st)
    return su, runner, S, st


def chunk_seconds(su, runner, S, st):
    """Wall seconds per step of one chunk from ``st``, and the state after it."""
    t = time.perf_counter()
    st, _ = runner(st)
    jax.block_until_ready(st)
    return (time.perf_counter() - t) / (S * su.n_sub), st


def side_by_side(runs, rounds: int = 5):
    """Best seconds per step of each of ``runs`` ((su, runner, S, st) tuples), their chunks interleaved
    round by round so that a change of the machine's load falls on all of them alike."""
    best = [np.inf] * len(runs)
    states = [r[3] for r in runs]
    for _ in range(rounds):
        for i, (su, runner, S, _) in enumerate(runs):
            c, states[i] = chunk_seconds(su, runner, S, states[i])
            healthy(su, states[i])
            best[i] = min(best[i], c)
    return best


def per_step(cfg, model=None, chunks: int = 3):
    """Online seconds per step after compilation (best chunk of ``chunks``), and the set-up."""
    su, runner, S, st = steady(cfg, model)
    return side_by_side([(su, runner, S, st)], chunks)[0], su


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="shorter windows (smoke test of the script)")
    ap.add_argument("--refined-window", type=float, default=0.001, help="simulated s per timed chunk on the refined mesh")
    ap.add_argument("--skip-refined", action="store_true", help="skip the summit-refined mesh")
    ap.add_argument("--skip-default", action="store_true", help="skip the default mesh (run the refined one)")
    ap.add_argument("--skip-scaling", action="store_true", help="skip the scaling tables")
    ap.add_argument("--refined-profile", type=float, default=0.0, metavar="T",
                    help="also time the modal solver on the refined mesh chunk by chunk up to T s of simulated time "
                         "(its cost per step follows the contact state: the timed window of the ratio is early)")
    ap.add_argument("--fingertip-profile", type=float, default=0.0, metavar="T",
                    help="also time the modal solver on the fingertip preset chunk by chunk up to T s of simulated time")
    ap.add_argument("--cache", default=None, help="an existing mode cache to reuse (default: a new, empty one: every "
                    "set-up is cold; with this, the reported set-up times are those of whatever the cache holds)")
    a = ap.parse_args()
    total = 0.25
    cache = a.cache or tempfile.mkdtemp(prefix="ridgedyn-modal-cache-")
    os.environ["RIDGEDYN_CACHE_DIR"] = cache
    print(f"# bench_modal on {os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')}, mode cache {cache}")

    if not a.skip_default:
        default_mesh(a, total)
    if not a.skip_refined:
        refined(a)
    if a.refined_profile > 0:
        refined_profile(a.refined_profile)
    if a.fingertip_profile > 0:
        fingertip_profile(a.fingertip_profile)
    if not a.skip_scaling:
        scaling(a)


def default_mesh(a, total: float):
    # 1. default mesh ------------------------------------------------------------------------------
    # both loops cost the same per step all along a run, so each is timed on a window (after its
    # compilation, best chunk) and scaled to 0.25 s; compilation and set-up are reported apart
    cfg_e = load_config(preset="dynamic", overrides={**DEFAULT, "dynamic.duration": 1.0, "dynamic.chunk_samples": 40})
    model = build_model(cfg_e)
    t = time.perf_counter()
    run_e = steady(cfg_e, model)
    cfg_m = cfg_e.replace(**{"dynamic.solver": "modal"})
    run_m = steady(cfg_m, model)
    run_d = steady(cfg_m.replace(**{"dynamic.modal_inverse": "double"}), model)
    pe, pm, pd = side_by_side([run_e, run_m, run_d], rounds=2 if a.quick else 5)
    t_all = time.perf_counter() - t
    sue, sum_ = run_e[0], run_m[0]
    cold = sum_.setup_seconds
    t = time.perf_counter()
    warm_su = build_any_setup(cfg_m, model)
    warm = time.perf_counter() - t
    te, tm = pe * total / sue.dt, pm * total / sum_.dt
    print(f"default mesh ({model.fe.ndof} dofs, {sue.contact_dofs.shape[0]} contact nodes), {total:g} s at 20 mm/s:")
    print(f"  explicit: dt {sue.dt:.3g} s, {pe * 1e6:.0f} us/step -> {te:.1f} s")
    print(f"  modal: {sum_.basis.n_modes} modes <= {cfg_m.dynamic.modal_cutoff:g} Hz, {sum_.candidates.size} candidates, "
          f"dt {sum_.dt:.3g} s, {pm * 1e6:.0f} us/step -> {tm:.1f} s; set-up cold {cold:.1f} s (modes + residual "
          f"{sum_.basis.setup_seconds:.1f} s), warm {warm:.2f} s (cache hit: {warm_su.basis.cached}); "
          f"{t_all:.1f} s spent measuring both (chunks interleaved, best of each)")
    print(f"  modal with the inverse in double precision (dynamic.modal_inverse=double): {pd * 1e6:.0f} us/step, "
          f"{pd / pm:.2f}x the single-precision step")
    print(f"  ratio explicit / modal online: {te / tm:.1f}x; with the warm set-up {te / (tm + warm):.1f}x, "
          f"with the cold one {te / (tm + cold):.1f}x")
    projection_floor(sum_.system, pe * total / sue.dt, total, rounds=2 if a.quick else 5)
    without_contact_solve(sum_.system, run_m[3], rounds=2 if a.quick else 5)
    contact_statistics(sum_.system, run_m[3])
    if not a.quick:
        one_window(model, cfg_m, sum_.basis.n_modes)


def _per_step(loop, args, steps: int) -> float:
    """Wall seconds per step of one call of the compiled ``loop`` of ``steps`` steps on ``args``."""
    t = time.perf_counter()
    jax.block_until_ready(loop(*args))
    return (time.perf_counter() - t) / steps


def without_contact_solve(system, state, rounds: int = 5, steps: int = 2000):
    """The modal step from a steady-sliding ``state``, in one loop of ``steps`` steps, against the same step with its
    contact solve replaced by one product with ``W`` at the warm-start forces (no Newton iteration): what the step
    costs beside its contact solve. Both loops compiled first, then timed in turn round by round; best and median."""
    from unittest import mock

    from ridgedyn.solvers.modal import contact

    def no_solve(W, u_free, X0, Y0, x_prev, level, shift, dshift, height, law, mu, ft0, fn0, factor, tol, max_iter):
        n = X0.shape[0]
        u = u_free + W @ jnp.concatenate([ft0, -fn0])
        return ft0, fn0, u[:n], u[n:], jnp.ones(n, jnp.int32), jnp.zeros(()), jnp.asarray(1), jnp.asarray(0), factor

    def compiled():   # the system is an argument, as in the chunk runner (its arrays not constants of the program)
        loop = eqx.filter_jit(lambda sysm, s: jax.lax.fori_loop(0, steps, lambda i, s: sysm.step(s), s))
        return loop.lower(system, state).compile()

    whole = compiled()
    with mock.patch.object(contact, "solve", no_solve):
        bare = compiled()
    times = {"whole": [], "bare": []}
    for _ in range(rounds):
        for key, loop in (("whole", whole), ("bare", bare)):
            times[key].append(_per_step(loop, (system, state), steps))
    f, b = min(times["whole"]), min(times["bare"])
    print(f"  the whole step, in one loop of {steps} steps from the steady state: {f * 1e6:.0f} us (median "
          f"{np.median(times['whole']) * 1e6:.0f}); with its contact solve replaced by one product with W: "
          f"{b * 1e6:.0f} us (median {np.median(times['bare']) * 1e6:.0f}); so the contact solve is "
          f"{(f - b) * 1e6:.0f} us, {(f - b) / f:.0%} of the step")


def contact_statistics(system, state, steps: int = 2000):
    """What the contact solve does on each of ``steps`` steps from ``state``: Newton iterations (and fresh
    inversions), how many entries of the contact pattern change, and the contact states, as means over the steps."""
    from ridgedyn.physics.contact import SLIP, STICK

    def body(c, _):
        s = system.step(c)
        return s, (s.iters, jnp.sum(s.pattern != c.pattern), jnp.sum(s.fn > 0), jnp.sum(s.cstate == STICK),
                   jnp.sum(s.cstate == SLIP))

    _, (it, changed, touching, stick, slip) = jax.jit(lambda s: jax.lax.scan(body, s, None, length=steps))(state)
    it, changed = np.asarray(it), np.asarray(changed)
    newton = it % 1000
    print(f"  the contact solve over {steps} steps from there: {newton.mean():.2f} Newton iterations a step "
          f"(1/2/3/4/5+: {', '.join(f'{np.mean(newton == k):.1%}' for k in (1, 2, 3, 4))}, {np.mean(newton >= 5):.1%}), "
          f"{np.mean(it // 1000):.3f} fresh inversions a step; the pattern changes on {np.mean(changed > 0):.0%} of "
          f"the steps ({changed.mean():.2f} entries a step); {np.mean(touching):.1f} nodes touching, "
          f"{np.mean(slip):.1f} slipping, {np.mean(stick):.2f} sticking")


def projection_floor(system, explicit_seconds: float, total: float, rounds: int = 5, steps: int = 2000):
    """The part of a modal step no contact solve can remove: the bulk's two products with the load DOFs' modes,
    ``Phi_L q`` (the free displacements) and ``Phi_L^T f`` (the modal load), timed alone in a loop of ``steps``
    steps (best of ``rounds``), with the step's own matrices and with the modes up to lower cutoffs, in double and
    single precision; and the ratio to the explicit solver (``explicit_seconds`` per ``total`` s) each would cap."""

    omega = np.asarray(system.omega)
    phi, phit = np.asarray(system.phi_L), np.asarray(system.phi_Lt)
    nL, m = phi.shape
    dt = float(system.dt)

    def best(k, dtype):
        A, At = jnp.asarray(phi[:, :k], dtype), jnp.asarray(phit[:k], dtype)

        def run(A, At, c):   # the matrices are arguments, as the chunk runner's are (not constants of the program)
            def body(_, c):
                q, f = c
                return q * 0.999 + 1e-3 * (At @ f), f * 0.999 + 1e-3 * (A @ q)

            return jax.lax.fori_loop(0, steps, body, c)

        loop = jax.jit(run)
        args = (A, At, (jnp.ones(k, dtype), jnp.ones(nL, dtype)))
        jax.block_until_ready(loop(*args))     # compiled before it is timed
        return min(_per_step(loop, args, steps) for _ in range(rounds))

    print(f"  the floor of a modal step: its two products with the modes at the {nL} load DOFs alone "
          f"(Phi_L q and Phi_L^T f, a loop of {steps} steps, best of {rounds}), dt {dt:.3g} s:")
    print("  | modes up to (Hz) | modes | float64 us/step | float32 us/step | ratio to explicit it caps (float64) |")
    for cut in (5e3, 1e4, None):
        k = m if cut is None else int(np.sum(omega <= 2 * np.pi * cut))
        if k == 0:
            continue
        f64, f32 = best(k, jnp.float64), best(k, jnp.float32)
        label = f"{omega[k - 1] / (2 * np.pi):.0f} (all)" if cut is None else f"{cut:g}"
        print(f"  | {label} | {k} | {f64 * 1e6:.1f} | {f32 * 1e6:.1f} | {explicit_seconds / (f64 * total / dt):.0f}x |")


def one_window(model, cfg, n_modes: int):
    """The cold eigen-solve by spectrum slicing (the default windows) against one shift-invert Lanczos
    window holding every mode, timed back to back on the same stiffness."""
    import scipy.sparse as sp

    from ridgedyn.physics.held_modes import active_reduction
    from ridgedyn.solvers.modal.basis import modes_below

    T, ma, _ = active_reduction(model, False, cfg.loading.core_mass)
    Ka = sp.csr_matrix(T.T @ model.fe.K @ T)
    times = {}
    for label, k in (("slicing (windows of 100)", 100), ("one window", int(1.2 * n_modes) + 8)):
        t = time.perf_counter()
        w, _ = modes_below(Ka, ma, cfg.dynamic.modal_cutoff, slice_modes=k)
        times[label] = time.perf_counter() - t
        assert w.size == n_modes, (label, w.size, n_modes)
    s, o = times.values()
    print(f"  eigen-solve of the {n_modes} modes, cold: spectrum slicing {s:.1f} s, one Lanczos window {o:.1f} s "
          f"({o / s:.1f}x)")


def refined_overrides(window: float) -> dict:
    """The refined-mesh case, its chunks ``window`` s long (at the default 20 kHz sampling), with short
    ramps: a short warm-up before the timing."""
    return {**DEFAULT, **REFINED, "dynamic.duration": 1.0, "dynamic.chunk_samples": max(1, int(round(window * 20000))),
            "loading.ramp_time": 1e-3, "scan.ramp_time": 5e-4}


def refined(a):
    # 2. refined summits ---------------------------------------------------------------------------
    w = a.refined_window if not a.quick else 0.001
    cfg_re = load_config(preset="dynamic", overrides=refined_overrides(w))
    model_r = build_model(cfg_re)
    h = summit_node_spacing(model_r, contact_dofs(model_r, "surface"))
    run_re = steady(cfg_re, model_r)
    cfg_rm = cfg_re.replace(**{"dynamic.solver": "modal"})
    try:
        run_rm = steady(cfg_rm, model_r)
        pe, pm = side_by_side([run_re, run_rm], rounds=2)
    except RunFailed as exc:
        pe = side_by_side([run_re], rounds=2)[0]
        print(f"refined summits ({model_r.fe.ndof} dofs, summit node spacing {h * 1e6:.2f} um): explicit "
              f"{pe * 1e6:.0f} us/step at dt {run_re[0].dt:.3g} s -> {pe * 0.25 / run_re[0].dt:.0f} s per 0.25 s; "
              f"modal: {exc}, no ratio")
        return
    sur, surm = run_re[0], run_rm[0]
    te, tm = pe * 0.25 / sur.dt, pm * 0.25 / surm.dt
    print(f"refined summits ({model_r.fe.ndof} dofs, summit node spacing {h * 1e6:.2f} um: "
          f"{50e-6 / h:.1f} nodes per 50 um), extrapolated to 0.25 s from {w:g} s:")
    print(f"  explicit: dt {sur.dt:.3g} s, {pe * 1e6:.0f} us/step -> {te:.0f} s")
    print(f"  modal: {surm.basis.n_modes} modes, {surm.candidates.size} candidates, dt {surm.dt:.3g} s, "
          f"{pm * 1e6:.0f} us/step -> {tm:.1f} s; set-up {surm.setup_seconds:.1f} s "
          f"({'warm: modes from the cache' if surm.basis.cached else 'cold'})")
    print(f"  ratio: {te / tm:.1f}x")


def refined_profile(until: float, chunk: float = 2.5e-3):
    """The modal solver's cost per step on the refined mesh, chunk by chunk from the start: unlike the
    explicit step, it follows the contact state (Newton iterations and Woodbury blocks per step)."""
    cfg = load_config(preset="dynamic", overrides={**refined_overrides(chunk), "dynamic.solver": "modal"})
    profile(cfg, until, "the refined mesh")


def fingertip_profile(until: float, chunk: float = 2.5e-3):
    """The same chunk-by-chunk profile on the ``fingertip`` preset (Prony skin, fluid core, force control,
    rounded crests on a 6.25 um contact band), its own ramps and defaults otherwise."""
    cfg = load_config(preset="fingertip", overrides={"dynamic.solver": "modal", "dynamic.duration": 1.0,
                                                     "dynamic.chunk_samples": max(1, int(round(chunk * 20000)))})
    profile(cfg, until, "the fingertip preset")


def profile(cfg, until: float, label: str):
    """Print the modal step's wall time, Newton iterations and contact counts chunk by chunk up to ``until`` s."""
    from ridgedyn.physics.contact import STICK

    t = time.perf_counter()
    su = build_any_setup(cfg)
    held = f" ({su.system.slots} contact slots)" if su.system.slotted else ""
    print(f"{label}: {su.basis.n_modes} modes, {su.candidates.size} candidates{held}, set-up {time.perf_counter() - t:.1f} s "
          f"({'modes from the cache' if su.basis.cached else 'cold'})")
    runner, S = make_runner(su)
    st = su.system.initial_state()
    print(f"modal on {label}, chunk by chunk ({S * su.sample_period * 1e3:g} ms each; the first includes "
          "compilation):")
    print("  | until (ms) | ms/step | Newton iterations/step (sampled) | fresh inversions (sampled steps) | nodes touching "
          "| sticking |")
    n, total, first = 0, 0.0, None
    while n * S * su.sample_period < until - 1e-12:
        t = time.perf_counter()
        before = st
        st, out = runner(st)
        jax.block_until_ready(st)
        if slots.outgrown(su.system, st):      # as run_dynamic does: the chunk again on 1.5x the slots
            grown, st = slots.grow(su.system, before)
            print(f"  | {n * S * su.sample_period * 1e3:.1f} | the {su.system.slots} slots overflowed: the chunk again on "
                  f"{grown.slots} ({time.perf_counter() - t:.1f} s lost) | | | | |", flush=True)
            su = dataclasses.replace(su, system=grown)
            runner, S = make_runner(su)
            continue
        healthy(su, st)
        c = time.perf_counter() - t
        w = c / (S * su.n_sub)
        total += c
        first = c if first is None else first
        n += 1
        cs = np.asarray(out["contact_state"])
        its, inv = np.asarray(out["solver_iterations"]), np.asarray(out["solver_factorizations"])
        print(f"  | {n * S * su.sample_period * 1e3:.1f} | {w * 1e3:.1f} | {np.mean(its):.2f} | {int(np.sum(inv))} "
              f"| {np.mean((cs > 0).sum(axis=1)):.0f} | {np.mean((cs == STICK).sum(axis=1)):.1f} |", flush=True)
    simulated = n * S * su.sample_period
    print(f"  {simulated * 1e3:g} ms simulated in {total:.1f} s of chunks ({total - first:.1f} s after the first, "
          f"which includes compilation)")


def scaling(a):
    print("modal online cost against the number of contact candidates (default mesh and cutoff):")
    print("  | ridges | candidates | modes | us/step | s per 0.25 s |")
    for nr in ((2, 4) if a.quick else (2, 4, 8, 20)):
        c = load_config(preset="dynamic", overrides={**DEFAULT, "geometry.n_ridges": nr, "dynamic.duration": 1.0,
                                                     "dynamic.solver": "modal", "dynamic.chunk_samples": 40})
        p, su = per_step(c)
        print(f"  | {nr} | {su.candidates.size} | {su.basis.n_modes} | {p * 1e6:.0f} | {p * 0.25 / su.dt:.1f} |")
    print("modal online cost against the cutoff (4 ridges):")
    print("  | cutoff (Hz) | modes | us/step |")
    for fc in ((5e3, 1e4) if a.quick else (5e3, 1e4, 2e4, 4e4)):
        c = load_config(preset="dynamic", overrides={**DEFAULT, "geometry.n_ridges": 4, "dynamic.duration": 1.0,
                                                     "dynamic.solver": "modal", "dynamic.modal_cutoff": fc,
                                                     "dynamic.chunk_samples": 40})
        p, su = per_step(c)
        print(f"  | {fc:g} | {su.basis.n_modes} | {p * 1e6:.0f} |")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_modal", "Modal against explicit solver")
