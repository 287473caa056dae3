"""``ridgedyn modes``: lowest natural frequencies (Hz) of the skin on its core (base fixed, or floating on the fluid core)."""
from __future__ import annotations

from ridgedyn.cli.commands.common import add_config_args, config_from_args


def register(sub) -> None:
    p = sub.add_parser("modes", help="lowest natural frequencies in Hz, one per line")
    add_config_args(p, output=None)
    p.add_argument("-n", type=int, default=6, help="number of frequencies (1..100)")
    p.add_argument("--lumped", action="store_true", help="use the HRZ-lumped mass (as the explicit solver does)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ridgedyn.config import ConfigError
    from ridgedyn.fem.model import build_model
    from ridgedyn.physics.fluid_core import skin_modes

    if not 1 <= args.n <= 100:
        raise ConfigError(f"-n must be in [1, 100], got {args.n}")
    cfg = config_from_args(args)
    m = build_model(cfg)
    f = skin_modes(m, cfg.core, args.n, lumped=args.lumped)
    for x in f:
        print(f"{x:.6g}")
    return 0
