"""``ridgedyn config``: print the resolved configuration (TOML) or the key reference (Markdown).

``ridgedyn config show [CONFIG] [--set ...] [--preset ...]`` validates and
prints what a run would use (loads back to the same configuration and hash);
``ridgedyn config reference`` prints the table of every key, unit and range;
``ridgedyn config check [CONFIG] [--set ...] [--mode ...]`` runs the validation pass of a run of
that kind (:mod:`ridgedyn.physics.preflight`: mesh size, surface file, stage requirements) and
prints the estimated DOF count. Nothing is built or solved, so these are the cheap way to check an
input file.
"""
from __future__ import annotations

from ridgedyn.cli.commands.common import add_config_args, config_from_args


def register(sub) -> None:
    p = sub.add_parser("config", help="print the resolved configuration or the key reference")
    actions = p.add_subparsers(dest="config_action", metavar="ACTION", parser_class=type(p))
    show = actions.add_parser("show", help="validate and print the resolved configuration as TOML")
    add_config_args(show, output=None)
    show.add_argument("--hash", action="store_true", help="print only the configuration hash")
    show.add_argument("--mode", default=None, choices=["quasistatic", "dynamic"],
                      help="resolve as a run of this kind does (dynamic: the dynamic preset unless one is named)")
    show.set_defaults(func=run_show)
    chk = actions.add_parser("check", help="run the validation pass of a run (nothing is built) and print its size")
    add_config_args(chk, output=None)
    chk.add_argument("--mode", default="dynamic", choices=sorted(CHECK_STAGES),
                     help="the kind of run to check for (default: dynamic)")
    chk.set_defaults(func=run_check)
    ref = actions.add_parser("reference", help="print every key with unit, default and allowed range (Markdown)")
    ref.set_defaults(func=run_reference)
    p.set_defaults(func=_missing_action)


def _missing_action(args) -> int:
    from ridgedyn.errors import UsageError

    raise UsageError("config needs an action: show, check or reference")


def run_show(args) -> int:
    cfg = config_from_args(args, mode=args.mode)
    if args.hash:
        print(cfg.hash())
    else:
        print(f"# ridgedyn resolved configuration, hash {cfg.hash()}")
        print(cfg.to_toml(), end="")
    return 0


#: Stages each kind of run goes through (what ``config check --mode`` validates).
CHECK_STAGES = {"mesh": ("mesh",), "quasistatic": ("mesh", "quasistatic"), "dynamic": ("mesh", "dynamic", "spectrum")}


def run_check(args) -> int:
    from ridgedyn.physics.preflight import preflight

    cfg = config_from_args(args, mode=args.mode)
    report = preflight(cfg, CHECK_STAGES[args.mode])
    print(f"ok: {', '.join(report.stages)} (preset {cfg.preset or 'none'}); about {report.dofs:.3g} DOFs, "
          f"{report.memory_bytes / 2**30:.2g} GiB; hash {cfg.hash()}")
    return 0


def run_reference(args) -> int:
    from ridgedyn.config import reference_table

    print(reference_table())
    return 0
