"""Arguments shared by the sub-commands."""
from __future__ import annotations

import argparse

from ridgedyn.config import PRESETS, Config, load_config


def add_config_args(p: argparse.ArgumentParser, output: str | None = "results") -> None:
    """Add ``CONFIG``, ``--set``, ``--preset`` and (optionally) ``-o/--output``."""
    p.add_argument("config", nargs="?", default=None, metavar="CONFIG", help="TOML configuration (default: built-in)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override one key (repeatable), e.g. --set friction.mu_static=0.3")
    p.add_argument("--preset", default=None, choices=sorted(PRESETS), help="start from a named preset")
    if output is not None:
        p.add_argument("-o", "--output", default=output, metavar="DIR", help=f"output folder (default: {output})")


def config_from_args(args: argparse.Namespace) -> Config:
    """Resolve preset, file and ``--set`` overrides into a validated Config."""
    return load_config(args.config, overrides=list(args.set), preset=args.preset)
