"""Errors every layer may raise: the leaf module of ridgedyn (it imports nothing of the package).

The command line turns :class:`ConfigError`, :class:`UsageError` and :class:`OutputError` into one
line on stderr and exit status 2; :class:`RunInterrupted` into 130 (SIGINT) or 143 (SIGTERM);
:class:`NumericalBlowUp` (and :class:`ModelLimitExceeded`) into exit status 1 with the samples before it kept.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["ConfigError", "UsageError", "OutputError", "NumericalBlowUp", "ModelLimitExceeded", "RunInterrupted",
           "DeprecatedKeyWarning"]


class ConfigError(ValueError):
    """Invalid configuration; the message names the field, value and allowed range."""


class UsageError(ValueError):
    """Bad command-line or API input other than configuration (e.g. a missing run file)."""


class OutputError(OSError):
    """An output location cannot be written; the message says which and why."""


class RunInterrupted(Exception):
    """SIGINT/SIGTERM during a run: ``dataset`` holds the samples so far, ``signum`` the signal."""

    def __init__(self, dataset, signum: int, checkpoint: Path | None):
        super().__init__(f"run interrupted by signal {signum}")
        self.dataset, self.signum, self.checkpoint = dataset, signum, checkpoint


class NumericalBlowUp(RuntimeError):
    """NaN or energy growth detected; ``dataset`` holds the samples before it."""

    def __init__(self, message: str, dataset):
        super().__init__(message)
        self.dataset = dataset


class ModelLimitExceeded(NumericalBlowUp):
    """The run left the range its model holds for (a skin compressed beyond small strain in force control); it stops
    as a :class:`NumericalBlowUp` does, ``dataset`` holding the samples up to that point."""


class DeprecatedKeyWarning(DeprecationWarning):
    """A deprecated configuration key or attribute name was used; the message names its replacement.

    The command line always shows it (one ``warning:`` line); in Python it follows the usual
    ``DeprecationWarning`` filters.
    """
