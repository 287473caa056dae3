"""``ridgedyn quasistatic`` and ``ridgedyn reproduce thesis`` sub-commands."""
from __future__ import annotations

import time


def register(sub) -> None:
    from ridgedyn.cli.commands.common import add_config_args

    p = sub.add_parser("quasistatic", help="quasi-static stick/slip cascade of the ridge tips (thesis algorithm)")
    add_config_args(p)
    p.set_defaults(func=run_quasistatic)
    r = sub.add_parser("reproduce", help="reproduce a publication's results (experiments, figures, comparison)")
    r.add_argument("target", choices=["thesis"], help="what to reproduce")
    r.add_argument("-o", "--output", default="reproduce", metavar="DIR", help="output folder (default: reproduce)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.set_defaults(func=run_reproduce)


def run_quasistatic(args) -> int:
    from ridgedyn.cli.commands.common import config_from_args
    from ridgedyn.files import ensure_output_dir, write_json
    from ridgedyn.results.io import write_netcdf
    from ridgedyn.fem.model import build_model

    from ridgedyn.apps.plots.quasistatic import write_figures
    from quasistatic.results import run, summary

    cfg = config_from_args(args)
    out = ensure_output_dir(args.output)
    t0 = time.perf_counter()
    model = build_model(cfg)
    ds = run(cfg, model)
    summ = summary(ds)
    write_netcdf(ds, out / "quasistatic.nc", cfg)
    write_json(out / "summary.json", summ, cfg)
    if cfg.output.figures:
        write_figures(ds, out, summ)
    lam, tr, cw = summ["slip_wavelength"], summ["transition_distance"], summ["cascade_wavelength"]
    um = lambda x: "none" if x is None else f"{x*1e6:.3f} um"  # noqa: E731
    print(f"{summ['iterations']} iterations, {summ['slip_events']} slip events, travel {um(summ['surface_travel'])}"
          f" ({time.perf_counter()-t0:.2f} s)")
    print(f"slip wavelength {um(lam)} (spread {um(summ['slip_wavelength_spread'])}), pattern period "
          f"{um(summ['slip_pattern_period'])}, thesis cascade wavelength {um(cw)}, transition {um(tr)}")
    print(f"sum of tip normal forces after compression {summ['sum_normal_force_initial']:.4f} N")
    print(f"wrote {out/'quasistatic.nc'}, {out/'summary.json'}" + (" and figures" if cfg.output.figures else ""))
    return 0


def run_reproduce(args) -> int:
    from ridgedyn.apps.reproduce import reproduce_thesis

    res = reproduce_thesis(args.output, progress=not args.quiet)
    print(f"wrote {res['comparison']} ({res['elapsed_s']:.1f} s)")
    return 0
