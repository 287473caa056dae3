"""Arguments shared by the sub-commands."""
from __future__ import annotations

import argparse

from ridgedyn.config import PRESETS, Config, load_config


def add_config_args(p: argparse.ArgumentParser, output: str | None = "results") -> None:
    """Add ``CONFIG``, ``--set``, ``--preset`` and (optionally) ``-o/--output``."""
    p.add_argument("config", nargs="?", default=None, metavar="CONFIG", help="TOML configuration (default: built-in)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override one key (repeatable), e.g. --set friction.mu_static=0.3")
    p.add_argument("--preset", default=None, choices=sorted(PRESETS),
                   help="start from a named preset (overrides the file's top-level preset key; default: the "
                        "file's, else the command's own: dynamic for dynamic runs, fingertip_section for the main job's dynamic stage, none otherwise)")
    if output is not None:
        p.add_argument("-o", "--output", default=output, metavar="DIR", help=f"output folder (default: {output})")


#: The preset of a dynamic run when neither ``--preset`` nor the file names one (flat-topped ridges in
#: surface contact on the coarse mesh). The same for ``dynamic`` and ``sweep --mode dynamic``.
DYNAMIC_PRESET = "dynamic"
#: The preset of the main job's dynamic stage: two ridges of the physical fingertip (Prony skin, fluid
#: core, force control, a fine random texture) with the modal solver.
MAIN_PRESET = "fingertip_section"

#: Default preset of each kind of run (:func:`ridgedyn.config.resolve_preset`).
MODE_PRESETS = {"dynamic": DYNAMIC_PRESET, "main": MAIN_PRESET}


def config_from_args(args: argparse.Namespace, mode: str | None = None, extra: list[str] | None = None) -> Config:
    """Resolve preset, file and ``--set`` overrides into a validated Config, as every command does.

    The preset is ``--preset``, else the file's top-level ``preset`` key, else the default of the
    kind of run ``mode`` (:data:`MODE_PRESETS`; none for quasi-static runs and mesh commands).
    ``extra`` overrides go before the user's ``--set`` ones.
    """
    return load_config(args.config, overrides=[*(extra or []), *args.set], preset=args.preset,
                       default_preset=MODE_PRESETS.get(mode))


#: Estimated DOF count above which a command says, before meshing, that building will take a while.
ANNOUNCE_DOFS = 50_000


def check_stages(cfg: Config, stages, command: str, context: str = "", inert: bool = True):
    """Run the validation pass for ``stages`` before anything runs; announce a large mesh on stderr.

    ``context`` is appended to a refusal's message (e.g. which stage of the main job refused); ``inert=False``
    leaves out the check of switched-off keys (:func:`ridgedyn.config.inert.check_job` does it for a job).
    """
    import sys

    from ridgedyn.errors import ConfigError
    from ridgedyn.physics.preflight import preflight

    try:
        report = preflight(cfg, stages, inert=inert)
    except ConfigError as exc:
        if not context:
            raise
        raise ConfigError(f"{exc} ({context})") from None
    if report.dofs > ANNOUNCE_DOFS:
        print(f"{command}: input checked; building a mesh of about {report.dofs:.3g} DOFs "
              f"(about {report.memory_bytes / 2**30:.2g} GiB), which takes a while", file=sys.stderr, flush=True)
    return report
