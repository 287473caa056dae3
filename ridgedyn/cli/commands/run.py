"""``ridgedyn run``: the main job on built-in defaults (what the README's quick start runs).

Stages, each writing into its own sub-folder of ``-o DIR`` as soon as it finishes
(a later failure never loses an earlier stage):

1. ``mesh/``: the thesis mesh (figure, ParaView file) and its lowest natural frequencies;
2. ``quasistatic/``: the thesis's stick/slip cascade on its own settings;
3. ``dynamic/``: dynamic sliding of the physical fingertip's two-ridge section (Prony skin on a
   fluid-filled core in force control, 50 mm/s over a fine random texture, the modal solver; the
   preset is ``--preset``, else the file's ``preset`` key, else ``fingertip_section``; the surface is
   ``random`` unless your configuration names one);
4. ``spectrum/``: the spectrum of stage 3's fluid pressure (the sensor signal), with the Pacinian
   band marked and each strong line traced to the texture, the ridges or a mode of the skin on its
   core with the contact held (``lines`` in ``spectrum.json``, printed as the stage ends); on a
   fluid core also ``spectrum/pac/``, the spectrum of the BioTac-like PAC channel of that pressure.

Every stage's configuration is validated (:mod:`ridgedyn.physics.preflight`, and the dynamic
stage's time step on its assembled mesh) before the first stage runs: bad input exits 2 with
nothing written. A key that the configuration switches off is refused only when no stage reads it
(:func:`ridgedyn.config.inert.check_job`): ``--set core.fluid_thickness=...`` is read by the dynamic
stage's fluid core although the thesis stages' rigid base ignores it.

A dynamic stage that fails (:class:`~ridgedyn.errors.NumericalBlowUp`) writes its samples up to the
failure into ``dynamic/``, names the cause on one line and exits 1 without the spectrum stage. An
interrupted one (SIGINT / SIGTERM) writes its samples so far and keeps its checkpoint: the same
command with ``--resume`` runs the earlier stages again and continues the dynamic stage from it.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from ridgedyn.cli.commands.common import add_config_args, check_stages, config_from_args
from ridgedyn.config.inert import check_job

STAGES = ("mesh", "quasistatic", "dynamic", "spectrum")


def register(sub) -> None:
    p = sub.add_parser("run", help="the main job: mesh and modes, thesis cascade, dynamic texture run, spectrum")
    add_config_args(p)
    p.add_argument("--skip", action="append", default=[], choices=STAGES, help="skip a stage (repeatable)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted dynamic stage from DIR/dynamic/dynamic.ckpt.npz (the stages before "
                        "it run again, in seconds)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _names_surface(args) -> bool:
    """Whether the user's file or --set chooses the surface kind."""
    if any(s.split("=", 1)[0].strip() == "surface.kind" for s in args.set):
        return True
    if args.config:
        import tomllib

        try:
            data = tomllib.loads(Path(args.config).read_text())
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            return False  # load_config reports the problem with the field named
        return isinstance(data.get("surface"), dict) and "kind" in data["surface"]
    return False


def _say(msg: str) -> None:
    print(msg, flush=True)


def run(args) -> int:
    from ridgedyn.files import ensure_output_dir

    stages = [s for s in STAGES if s not in args.skip]
    # resolve and validate every stage's configuration before anything runs
    cfg_thesis = config_from_args(args)
    dyn_extra = [] if _names_surface(args) else ["surface.kind=random"]
    cfg_dyn = config_from_args(args, mode="main", extra=dyn_extra)
    part = lambda stage: cfg_thesis if stage in ("mesh", "quasistatic") else cfg_dyn  # noqa: E731
    # a key is refused as switched off only if no stage reads it (the --set goes to both configurations)
    check_job([(c, tuple(s for s in stages if part(s) is c)) for c in (cfg_thesis, cfg_dyn)])
    for stage in stages:
        check_stages(part(stage), [stage], "run", context=f"main job stage '{stage}'; --skip {stage} leaves it out",
                     inert=False)
    setup = None
    if "dynamic" in stages and cfg_dyn.dynamic.solver == "explicit":
        # the explicit time-step check needs the assembled mesh; the modal solver's checks are all in the
        # validation pass above, and its set-up (the modes) is the dynamic stage's own work
        from ridgedyn.errors import ConfigError
        from ridgedyn.solvers.explicit.setup import build_setup

        try:
            setup = build_setup(cfg_dyn)
        except ConfigError as exc:
            raise ConfigError(f"{exc} (main job stage 'dynamic'; --skip dynamic leaves it out)") from None
    if args.resume:
        from ridgedyn.errors import ConfigError

        ckpt = Path(args.output) / "dynamic" / "dynamic.ckpt.npz"
        if "dynamic" not in stages or not ckpt.is_file():
            raise ConfigError(f"--resume: no checkpoint at {str(ckpt)!r} (an interrupted dynamic stage leaves one)"
                              if "dynamic" in stages else "--resume continues the dynamic stage, which --skip leaves out")
    out = ensure_output_dir(args.output)
    n = len(stages)
    t_all = time.perf_counter()
    ds_dyn = model_dyn = None
    for i, stage in enumerate(stages, 1):
        t0 = time.perf_counter()
        sub = ensure_output_dir(out / stage)
        if stage == "mesh":
            line = _stage_mesh(cfg_thesis, sub)
        elif stage == "quasistatic":
            line = _stage_quasistatic(cfg_thesis, sub)
        elif stage == "dynamic":
            from ridgedyn.errors import NumericalBlowUp

            try:
                ds_dyn, model_dyn, line = _stage_dynamic(cfg_dyn, sub, progress=not args.no_progress, setup=setup,
                                                         resume=args.resume)
            except NumericalBlowUp as exc:   # its results up to the failure are written; the spectrum is not run
                print(f"error: [{i}/{n}] dynamic: {exc} They are in {sub}/; the later stages were not run.",
                      file=sys.stderr)
                return 1
        else:
            if ds_dyn is None:
                from ridgedyn.results.io import read_netcdf

                prev = out / "dynamic" / "dynamic.nc"
                if not prev.exists():
                    _say(f"[{i}/{n}] spectrum: skipped (no dynamic run in {prev})")
                    continue
                ds_dyn = read_netcdf(prev)
            line = _stage_spectrum(ds_dyn, cfg_dyn, sub, model_dyn)
        _say(f"[{i}/{n}] {stage} ({time.perf_counter() - t0:.1f} s): {line}")
    _say(f"done in {time.perf_counter() - t_all:.1f} s; results in {out}/ ({', '.join(stages)})")
    return 0


def _stage_mesh(cfg, out: Path) -> str:
    from ridgedyn.fem.assembly import natural_frequencies
    from ridgedyn.fem.model import build_model
    from ridgedyn.apps.outputs import write_mesh_outputs

    model = build_model(cfg)
    f = natural_frequencies(model.fe.K, model.fe.M, model.free, 6)
    write_mesh_outputs(model, cfg, out, extra={"frequencies_hz": f}, name="modes.json")
    return (f"{model.fe.ndof} dofs, min angle {model.skin.min_angle:.0f} deg; lowest natural frequencies "
            f"{', '.join(f'{x:.0f}' for x in f[:4])} Hz")


def _stage_quasistatic(cfg, out: Path) -> str:
    import quasistatic
    from ridgedyn.apps.plots.quasistatic import write_figures

    from ridgedyn.files import write_json

    from ridgedyn.results.io import write_netcdf

    ds = quasistatic.run(cfg)
    s = quasistatic.summary(ds)
    write_netcdf(ds, out / "quasistatic.nc", cfg)
    write_json(out / "summary.json", s, cfg)
    if cfg.output.figures:
        write_figures(ds, out, s)
    return (f"slip wavelength {s['slip_wavelength'] * 1e6:.2f} um (thesis 2.4-2.8 um), transition "
            f"{s['transition_distance'] * 1e6:.1f} um, sum of tip normal forces {s['sum_normal_force_initial']:.3f} N")


def _stage_dynamic(cfg, out: Path, progress: bool, setup=None, resume: bool = False):
    from ridgedyn import interrupts
    from ridgedyn.errors import NumericalBlowUp, RunInterrupted
    from ridgedyn.fem.model import build_model
    from ridgedyn.solvers.run import run_dynamic
    from ridgedyn.apps.outputs import write_dynamic_outputs as write_outputs

    t0 = time.perf_counter()
    ckpt = out / "dynamic.ckpt.npz"
    model = setup.model if setup is not None else build_model(cfg)   # kept for the spectrum's held-contact modes
    try:
        ds = run_dynamic(cfg, model=model, setup=setup, progress=progress, checkpoint_path=ckpt, resume=resume)
    except RunInterrupted as exc:   # as `ridgedyn dynamic`: the samples so far written, the checkpoint kept
        write_outputs(out, exc.dataset, cfg, time.perf_counter() - t0)
        print(f"partial results ({exc.dataset.sizes['time']} samples) in {out}/dynamic.nc; continue with the same "
              f"command and --resume (checkpoint {ckpt})", file=sys.stderr)
        interrupts.raise_for(exc.signum)
    except NumericalBlowUp as exc:
        write_outputs(out, exc.dataset, cfg, time.perf_counter() - t0)
        raise
    s = write_outputs(out, ds, cfg, time.perf_counter() - t0)  # the same files as `ridgedyn dynamic`
    if ckpt.exists():
        ckpt.unlink()
    print("", file=sys.stderr, flush=True)
    return ds, model, (f"{cfg.dynamic.duration * 1e3:g} ms over a {cfg.surface.kind} surface at "
                f"{cfg.scan.velocity * 1e3:g} mm/s ({cfg.geometry.n_ridges} ridges, {cfg.material.model} skin on a "
                f"{cfg.core.model} core, {cfg.dynamic.solver} solver): {s['steps']} steps, mean normal force "
                f"{s['mean_normal_force']:.3f} N, stick fraction {s['stick_fraction']:.2f}, energy balance error "
                f"{s['energy_balance_error']:.1e}")


def _stage_spectrum(ds, cfg, out: Path, model=None) -> str:
    from ridgedyn.apps.line_report import format_lines
    from ridgedyn.apps.spectrum_report import write_spectrum

    r = write_spectrum(ds, "pressure", out, cfg, explain=True, model=model)
    name = "fluid pressure" if cfg.core.model == "fluid" else "pressure proxy (load / base area)"
    head = (f"{name}: peak {r['peak_frequency']:.0f} Hz, {cfg.spectrum.band_low:g}-{cfg.spectrum.band_high:g} Hz "
            f"band fraction {r['band_fraction']:.3f}, spectral centroid {r['spectral_centroid']:.0f} Hz; lowest "
            f"held-contact modes {', '.join(f'{x:.0f}' for x in r['held_contact_modes'][:3])} Hz; its lines:")
    rows = [head, *format_lines(r)]
    if cfg.core.model == "fluid":   # what a BioTac-like sensor records: the fluid pressure's PAC channel
        pac = write_spectrum(ds, "pressure", out / "pac", cfg.replace(**{"spectrum.sensor": "biotac"}))
        rows.append(f"PAC channel ({cfg.spectrum.sensor_rate:g} Hz, pac/): peak {pac['peak_frequency']:.0f} Hz, "
                    f"{cfg.spectrum.band_low:g}-{cfg.spectrum.band_high:g} Hz band fraction {pac['band_fraction']:.3f}")
    return "\n    ".join(rows)
