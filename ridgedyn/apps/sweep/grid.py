"""Sweep grids: runners by mode name, ``--param`` parsing, factorial / zipped points."""
from __future__ import annotations

import dataclasses
import importlib
import itertools
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ridgedyn.config import SECTIONS, Config, ConfigError, parse_value


#: Built-in runners: mode name -> ``"module:function"`` with ``function(cfg) -> (Dataset, summary dict)``.
RUNNERS: dict[str, str] = {
    "quasistatic": "ridgedyn.apps.sweep.grid:run_quasistatic",
    "dynamic": "ridgedyn.apps.sweep.grid:run_dynamic",
}

_zip = zip  # the builtin, shadowed by the ``zip`` keyword of the public functions

#: Free disk space (bytes) required per point still to run, checked before the sweep starts.
MIN_FREE_PER_POINT = 1 << 20

#: Largest number of points a single sweep may have.
MAX_POINTS = 1_000_000



# ----------------------------------------------------------------------------- runners

def run_quasistatic(cfg: Config):
    """Runner of ``mode = "quasistatic"``: ``quasistatic.run`` + ``quasistatic.summary``."""
    import quasistatic

    ds = quasistatic.run(cfg)
    return ds, quasistatic.summary(ds)


def run_dynamic(cfg: Config):
    """Runner of ``mode = "dynamic"``: ``ridgedyn.solvers.run.run_dynamic`` + ``summarize``.

    It runs in the sweep's own worker processes (or in the caller's, which :func:`run_sweep` has
    checked is in 64-bit mode), so it switches JAX to 64 bits for the worker. A point's
    :class:`~ridgedyn.solvers.resolution.StickResolutionWarning` is left to the sweep's own one
    (:func:`ridgedyn.apps.sweep.warn_short_stick_phases`).
    """
    from ridgedyn import enable_x64
    from ridgedyn.solvers import run as dynamics

    enable_x64()
    # the sweep has its own progress bar, and reports the points with short stick phases at its end, in one line
    ds = dynamics.run_dynamic(cfg, progress=False, warn_stick=False)
    return ds, dynamics.summarize(ds)


def register_runner(name: str, spec: str) -> None:
    """Add a mode: ``spec`` is ``"module:function"`` importable in every worker."""
    if ":" not in spec:
        raise ValueError(f"runner spec must look like 'module:function', got {spec!r}")
    RUNNERS[name] = spec


def resolve_runner(mode: str | Callable) -> Callable:
    """The runner callable for a mode name, a ``"module:function"`` spec or a callable."""
    if callable(mode):
        return mode
    spec = RUNNERS.get(mode, mode)
    if ":" not in spec:
        raise ConfigError(f"--mode must be one of {', '.join(sorted(RUNNERS))} or module:function, got {mode!r}")
    module, _, attr = spec.partition(":")
    obj = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


# ----------------------------------------------------------------------------- grid

def _field_meta(key: str):
    sec, _, name = key.partition(".")
    cls = SECTIONS.get(sec)
    if cls is None or not name:
        raise ConfigError(f"--param {key!r}: unknown key; keys look like section.key with section in: "
                          f"{', '.join(SECTIONS)}")
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f.metadata
    known = ", ".join(sorted(f.name for f in dataclasses.fields(cls)))
    raise ConfigError(f"--param {key!r}: unknown key; allowed in [{sec}]: {known}")


def parse_param(text: str) -> tuple[str, list]:
    """Parse one ``--param`` specification.

    ``key=start:stop:count`` gives ``count`` evenly spaced numbers from
    ``start`` to ``stop`` inclusive (``numpy.linspace``); ``key=a,b,c`` gives
    the listed values (each parsed as a TOML value, bare words as strings);
    ``key=a`` a single value.

    Returns
    -------
    key : str
        Dotted configuration key, checked to exist.
    values : list
        The values, validated later against the key's range when the points'
        configurations are built.

    Raises
    ------
    ConfigError
        Naming ``--param`` and the key when the text is malformed.
    """
    if not isinstance(text, str) or "=" not in text:
        raise ConfigError(f"--param expects section.key=start:stop:count or section.key=a,b,..., got {text!r}")
    key, _, rhs = text.partition("=")
    key, rhs = key.strip(), rhs.strip()
    _field_meta(key)
    if not rhs:
        raise ConfigError(f"--param {key}: no values given")
    parts = rhs.split(":")
    if len(parts) == 3 and all(p.strip() for p in parts):
        try:
            start, stop = float(parts[0]), float(parts[1])
            count = int(parts[2])
        except ValueError:
            raise ConfigError(f"--param {key}: a range is start:stop:count with numbers and an integer count, "
                              f"got {rhs!r}") from None
        if not (math.isfinite(start) and math.isfinite(stop) and math.isfinite(stop - start)):
            raise ConfigError(f"--param {key}: range ends must be finite numbers a finite distance apart, got {rhs!r}")
        if not 1 <= count <= MAX_POINTS:
            raise ConfigError(f"--param {key}: count must be in [1, {MAX_POINTS}], got {count}")
        values = [float(v) for v in np.linspace(start, stop, count)]
        return key, values
    if len(parts) != 1:
        raise ConfigError(f"--param {key}: a range is start:stop:count, got {rhs!r}")
    items = [s.strip() for s in rhs.split(",")]
    if any(not s for s in items):
        raise ConfigError(f"--param {key}: empty value in list {rhs!r}")
    return key, [parse_value(s) for s in items]


@dataclass(frozen=True)
class SweepPoint:
    """One configuration of a sweep.

    Attributes
    ----------
    index : tuple of int
        Position in the grid (one index per parameter; one index in zip mode).
    values : dict
        Swept key -> value as resolved by the configuration (e.g. ints coerced).
    config : Config
    """

    index: tuple
    values: dict
    config: Config = field(repr=False)

    @property
    def hash(self) -> str:
        return self.config.hash()

    def label(self) -> str:
        return ", ".join(f"{k}={v!r}" for k, v in self.values.items())


def build_points(base: Config, params: Sequence[tuple[str, list]], zip: bool = False) -> list[SweepPoint]:
    """Every point of the grid, each validated (bad values fail before anything runs).

    Raises
    ------
    ConfigError
        On a duplicated key, unequal list lengths in zip mode, too many
        points, or a value the configuration rejects (naming the field).
    """
    keys = [k for k, _ in params]
    if not keys:
        raise ConfigError("--param: give at least one swept parameter (section.key=values)")
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ConfigError(f"--param {dup[0]} given more than once")
    lists = [list(v) for _, v in params]
    if zip:
        n = {len(v) for v in lists}
        if len(n) != 1:
            raise ConfigError("--zip needs every --param list to have the same length, got "
                              + ", ".join(f"{k}: {len(v)}" for k, v in params))
        combos = [((i,), tuple(v[i] for v in lists)) for i in range(len(lists[0]))]
    else:
        total = math.prod(len(v) for v in lists)
        if total > MAX_POINTS:
            raise ConfigError(f"--param: the full factorial grid has {total} points, more than {MAX_POINTS}")
        combos = [(idx, tuple(lists[j][i] for j, i in enumerate(idx)))
                  for idx in itertools.product(*(range(len(v)) for v in lists))]
    points = []
    for idx, vals in combos:
        cfg = base.replace(**dict(_zip(keys, vals)))
        resolved = {k: getattr(getattr(cfg, k.partition(".")[0]), k.partition(".")[2]) for k in keys}
        points.append(SweepPoint(idx, resolved, cfg))
    seen: dict[str, SweepPoint] = {}
    for p in points:
        if p.hash in seen:
            raise ConfigError(f"--param: points {seen[p.hash].label()} and {p.label()} are the same configuration "
                              "(a value is repeated)")
        seen[p.hash] = p
    return points


# ----------------------------------------------------------------------------- one point
