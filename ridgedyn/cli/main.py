"""Command-line interface: ``ridgedyn <command> ...``.

Each command lives in its own module exposing ``register(subparsers)``, which
adds a sub-parser whose ``func(args) -> int`` runs it. Errors of the user's
making (:class:`~ridgedyn.config.ConfigError`, :class:`~ridgedyn.results.io.OutputError`,
:class:`UsageError`) become one line on stderr and exit status 2; an
interrupt exits 130 (SIGINT) or 143 (SIGTERM); signals are handled by
:mod:`ridgedyn.interrupts` (:func:`~ridgedyn.interrupts.handle_signals` around the command).
"""
from __future__ import annotations

import argparse
import importlib
import signal
import sys
import warnings

from ridgedyn import __version__, interrupts
from ridgedyn.errors import ConfigError, DeprecatedKeyWarning, OutputError, RunInterrupted, UsageError

#: Modules providing sub-commands, in the order ``--help`` lists them.
COMMANDS = [
    "ridgedyn.cli.commands.run",
    "ridgedyn.cli.commands.mesh",
    "ridgedyn.cli.commands.modes",
    "ridgedyn.cli.commands.sweep",
    "ridgedyn.cli.commands.export",
    "ridgedyn.cli.commands.config",
    "ridgedyn.cli.commands.spectrum",
    "ridgedyn.cli.commands.quasistatic",
    "ridgedyn.cli.commands.dynamic",
]




def _one_line(text: str) -> str:
    """``text`` with line breaks and other non-printable characters escaped, so a message stays one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own convention)
        self.exit(2, f"usage error: {_one_line(message)}\n")


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings on the command line: one line, no source path."""
    print(f"warning: {_one_line(message)}", file=sys.stderr if file is None else file)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ridgedyn", description="Fingerprint-ridged skin sliding over textures (FE).")
    parser.add_argument("--version", action="version", version=f"ridgedyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def _process_settings() -> None:
    """What the command line sets for its own process (a library import sets nothing):
    64-bit JAX (the explicit dynamics needs it; worker processes inherit the environment variables);
    JAX's persistent compilation cache in ``xla/`` under ``$RIDGEDYN_CACHE_DIR`` (default ``~/.cache/ridgedyn``)
    unless ``JAX_COMPILATION_CACHE_DIR`` is set (empty: no cache), every program in it, so that a run repeated in a
    new process, or with other parameter values of the same shapes, loads its compiled programs instead of compiling
    them; and the file-only ``Agg`` matplotlib backend unless one is chosen
    (``MPLBACKEND``)."""
    import os

    from ridgedyn.files import cache_root

    os.environ["JAX_ENABLE_X64"] = "1"
    xla_cache = os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", str(cache_root() / "xla"))
    # every program, not only those that took a second to compile: a run's dozens of small ones add up to seconds
    every_program = "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in os.environ
    if every_program:
        os.environ["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] = "0"
    if "jax" in sys.modules:   # imported before: it read its environment variables then
        config = sys.modules["jax"].config
        config.update("jax_enable_x64", True)
        config.update("jax_compilation_cache_dir", xla_cache)
        if every_program:
            config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    if not os.environ.get("MPLBACKEND"):
        import matplotlib

        matplotlib.use("Agg")


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    _process_settings()
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with interrupts.handle_signals(), warnings.catch_warnings():
            warnings.showwarning = _show_warning
            warnings.simplefilter("always", DeprecatedKeyWarning)  # a deprecated key is always named
            status = int(args.func(args) or 0)
            interrupts.check()  # a signal swallowed by a finaliser still ends as an interrupt
            return status
    except ConfigError as exc:
        print(f"config error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (OutputError, UsageError) as exc:
        print(f"error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except RunInterrupted as exc:  # a run that stopped at a clean point (its checkpoint written)
        return _interrupted(exc.signum)
    except KeyboardInterrupt:
        return _interrupted(signal.SIGINT)
    except interrupts.Terminated:
        return _interrupted(signal.SIGTERM)


def _interrupted(signum: int) -> int:
    """One line on stderr; exit status 128 + signal number (130 SIGINT, 143 SIGTERM)."""
    name = "interrupted (SIGINT)" if signum == signal.SIGINT else "terminated (SIGTERM)"
    print(f"{name}: finished results were kept", file=sys.stderr)
    return 128 + int(signum)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
