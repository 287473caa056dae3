"""``ridgedyn dynamic``: dynamic sliding over a texture (``dynamic.solver``: explicit or modal) -> DIR/dynamic.nc,
summary.json, figures."""
from __future__ import annotations

import math
import sys
import time

from ridgedyn import interrupts
from ridgedyn.apps.outputs import write_dynamic_outputs as write_outputs
from ridgedyn.cli.commands.common import DYNAMIC_PRESET, add_config_args, check_stages, config_from_args

#: Preset under a dynamic run when neither --preset nor the file names one (the same rule as every command).
DEFAULT_PRESET = DYNAMIC_PRESET


def register(sub) -> None:
    p = sub.add_parser("dynamic", help=f"dynamic sliding run, explicit or modal solver (default preset: {DEFAULT_PRESET})")
    add_config_args(p)
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from DIR/dynamic.ckpt.npz")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from ridgedyn.solvers.run import NumericalBlowUp, RunInterrupted, build_any_setup, run_dynamic
    from ridgedyn.files import ensure_output_dir

    cfg = config_from_args(args, mode="dynamic")
    check_stages(cfg, ["mesh", "dynamic"], "dynamic")
    # the time-step checks need the assembled mesh: before anything is written
    setup = build_any_setup(cfg, progress=not args.no_progress)
    out = ensure_output_dir(args.output)
    ckpt = out / "dynamic.ckpt.npz"
    if getattr(setup, "solver", "explicit") == "modal":
        b = setup.basis
        print(f"dynamic (modal): {setup.model.fe.ndof} dofs, {b.n_modes} modes up to {cfg.dynamic.modal_cutoff:g} Hz, "
              f"{setup.candidates.size} of {setup.contact_dofs.shape[0]} contact nodes in the contact solve, "
              f"dt = {setup.dt:.4g} s, {setup.n_samples * setup.n_sub} steps, {setup.n_samples} samples at "
              f"{1 / setup.sample_period:g} Hz; set-up {setup.setup_seconds:.1f} s "
              f"({'modes from the cache' if b.cached else f'modes and residual flexibility {b.setup_seconds:.1f} s'})",
              file=sys.stderr)
    else:
        print(f"dynamic: {setup.model.fe.ndof} dofs, {setup.contact_dofs.shape[0]} contact nodes, dt = {setup.dt:.4g} s "
              f"(stable {setup.dt_stable:.4g} s), {setup.n_samples * setup.n_sub} steps, "
              f"{setup.n_samples} samples at {1 / setup.sample_period:g} Hz", file=sys.stderr)
    if getattr(setup, "mass_scaling", None) is not None and setup.mass_scaling.n_scaled:
        ms = setup.mass_scaling
        print(f"dynamic: selective mass scaling: {ms.n_scaled} elements, added mass {100 * ms.added_mass_fraction:.3g} % "
              f"(undamped stable step {ms.dt_stable_undamped:.4g} s)", file=sys.stderr)
    t0 = time.perf_counter()
    try:
        ds = run_dynamic(cfg, setup=setup, progress=not args.no_progress, checkpoint_path=ckpt, resume=args.resume)
    except RunInterrupted as exc:
        write_outputs(out, exc.dataset, cfg, time.perf_counter() - t0)
        print(f"partial results ({exc.dataset.sizes['time']} samples) in {out}/dynamic.nc; "
              f"continue with --resume (checkpoint {ckpt})", file=sys.stderr)
        interrupts.raise_for(exc.signum)  # KeyboardInterrupt / Terminated: the CLI exits 130 / 143
    except NumericalBlowUp as exc:
        write_outputs(out, exc.dataset, cfg, time.perf_counter() - t0)
        print(f"error: {exc}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    s = write_outputs(out, ds, cfg, wall)
    if ckpt.exists():
        ckpt.unlink()
    phases = s['stick_phase_steps']
    phases = "no stick phase" if phases is None or not math.isfinite(phases) else f"phases of {phases:.3g} steps"
    print(f"{s['steps']} steps in {wall:.1f} s ({s['steps'] / wall:.0f} steps/s); mean normal force "
          f"{s['mean_normal_force']:.4g} N, stick fraction {s['stick_fraction']:.3f} ({phases}), "
          f"{s['slip_events']} slip events, "
          f"energy balance error {s['energy_balance_error']:.2e}")
    print(f"results in {out}/ (dynamic.nc, summary.json" + (", forces.png, contact_states.png, energies.png)"
                                                          if cfg.output.figures else ")"))
    return 0
