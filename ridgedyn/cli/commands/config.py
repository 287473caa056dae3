"""``ridgedyn config``: print the resolved configuration (TOML) or the key reference (Markdown).

``ridgedyn config show [CONFIG] [--set ...] [--preset ...]`` validates and
prints what a run would use (loads back to the same configuration and hash);
``ridgedyn config reference`` prints the table of every key, unit and range.
Nothing is built or solved, so it is also the cheap way to check an input file.
"""
from __future__ import annotations

from ridgedyn.cli.commands.common import add_config_args, config_from_args


def register(sub) -> None:
    p = sub.add_parser("config", help="print the resolved configuration or the key reference")
    actions = p.add_subparsers(dest="config_action", metavar="ACTION", parser_class=type(p))
    show = actions.add_parser("show", help="validate and print the resolved configuration as TOML")
    add_config_args(show, output=None)
    show.add_argument("--hash", action="store_true", help="print only the configuration hash")
    show.set_defaults(func=run_show)
    ref = actions.add_parser("reference", help="print every key with unit, default and allowed range (Markdown)")
    ref.set_defaults(func=run_reference)
    p.set_defaults(func=_missing_action)


def _missing_action(args) -> int:
    from ridgedyn.errors import UsageError

    raise UsageError("config needs an action: show or reference")


def run_show(args) -> int:
    cfg = config_from_args(args)
    if args.hash:
        print(cfg.hash())
    else:
        print(f"# ridgedyn resolved configuration, hash {cfg.hash()}")
        print(cfg.to_toml(), end="")
    return 0


def run_reference(args) -> int:
    from ridgedyn.config import reference_table

    print(reference_table())
    return 0
