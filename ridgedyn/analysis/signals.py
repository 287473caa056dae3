"""Load a sampled signal from a run file (netCDF with a ``time`` coordinate) or a CSV of time, value.

Anything with a uniformly sampled ``time`` coordinate can be analysed like a
simulation: a ridgedyn dynamic run, a recorded sensor signal converted to
netCDF, or a two-column CSV (``time`` in s, value in SI units; a header row
and ``#`` comment lines are allowed). Bad input raises
:class:`ridgedyn.cli.UsageError` with a one-line message.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Relative spread of the sample spacing above which the record is linearly resampled.
UNIFORM_TOL = 1e-3


@dataclass(frozen=True)
class Signal:
    """One sampled signal.

    Attributes
    ----------
    values : ndarray, shape (n,)
        Samples, in ``unit``.
    fs : float
        Sample rate, Hz.
    t0 : float
        Time of the first sample, s.
    name, unit : str
        Variable name and unit (``"?"`` when the file does not say).
    source : str
        File it came from.
    """

    values: np.ndarray
    fs: float
    t0: float
    name: str
    unit: str
    source: str

    @property
    def time(self) -> np.ndarray:
        """Sample times, s, shape (n,)."""
        return self.t0 + np.arange(self.values.size) / self.fs


def _usage(msg: str):
    from ridgedyn.errors import UsageError

    return UsageError(msg)


def _uniform(t: np.ndarray, x: np.ndarray, source: str) -> tuple[np.ndarray, float, float]:
    """Check the time axis; return (values on a uniform grid, fs, t0)."""
    if t.size < 8:
        raise _usage(f"{source}: {t.size} samples; a spectrum needs at least 8")
    if not np.all(np.isfinite(t)):
        raise _usage(f"{source}: the time coordinate contains NaN or infinite values")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise _usage(f"{source}: the time coordinate must increase strictly")
    step = float(np.median(dt))
    if np.max(np.abs(dt - step)) > UNIFORM_TOL * step:
        import warnings

        warnings.warn(f"{source}: time is not uniformly sampled; resampled linearly at {1 / step:g} Hz",
                      RuntimeWarning, stacklevel=3)
        n = int(np.floor((t[-1] - t[0]) / step)) + 1
        grid = t[0] + step * np.arange(n)
        x = np.interp(grid, t, x)
        return x, 1.0 / step, float(t[0])
    fs = (t.size - 1) / float(t[-1] - t[0])
    return x, fs, float(t[0])


def list_signals(ds) -> list[str]:
    """Names of the variables of ``ds`` that have a ``time`` dimension."""
    return [str(v) for v in ds.data_vars if "time" in ds[v].dims]


#: Variables renamed since earlier versions: current name -> name in older run files.
FORMER_NAMES = {"base_sensor_pressure": "base_patch_pressure"}


def _resolve_name(ds, name: str) -> str:
    """``name``, or the variable it was (or is now) called in ``ds`` (files written before a rename)."""
    if name in ds.data_vars:
        return name
    if FORMER_NAMES.get(name) in ds.data_vars:
        return FORMER_NAMES[name]
    current = {v: k for k, v in FORMER_NAMES.items()}.get(name)
    if current in ds.data_vars:
        import warnings

        from ridgedyn.errors import DeprecatedKeyWarning
        warnings.warn(f"variable {name} is now called {current}", DeprecatedKeyWarning, stacklevel=3)
        return current
    return name


def from_dataset(ds, name: str, select: dict[str, int] | None = None, source: str = "dataset") -> Signal:
    """Extract variable ``name`` from an ``xarray.Dataset`` with a ``time`` coordinate.

    Variables with dimensions besides ``time`` (e.g. ``probe``) need ``select``
    = {dim: index} for each of them. A variable renamed since (:data:`FORMER_NAMES`) is found under
    either name.
    """
    if "time" not in ds.coords and "time" not in ds.variables:
        raise _usage(f"{source} has no 'time' coordinate")
    name = _resolve_name(ds, name)
    if name not in ds.data_vars:
        have = ", ".join(list_signals(ds)) or "none"
        raise _usage(f"{source} has no variable {name!r}; time signals in it: {have}")
    da = ds[name]
    if "time" not in da.dims:
        raise _usage(f"variable {name!r} in {source} does not depend on time (dims {da.dims})")
    select = dict(select or {})
    for dim, idx in select.items():
        if dim not in da.dims or dim == "time":
            raise _usage(f"--index {dim}={idx}: {name!r} has no dimension {dim!r} (dims {da.dims})")
        size = da.sizes[dim]
        if not -size <= idx < size:
            raise _usage(f"--index {dim}={idx} is out of range [0, {size - 1}] for {name!r}")
        da = da.isel({dim: idx})
    extra = [d for d in da.dims if d != "time"]
    if extra:
        raise _usage(f"variable {name!r} has dimensions {extra} besides time; choose with --index DIM=I")
    t = np.asarray(ds["time"].values, dtype=float)
    x = np.asarray(da.values, dtype=float)
    if not np.all(np.isfinite(x)):
        raise _usage(f"variable {name!r} in {source} contains NaN or infinite values")
    x, fs, t0 = _uniform(t, x, source)
    label = name + "".join(f"[{d}={i}]" for d, i in select.items())
    return Signal(values=x, fs=fs, t0=t0, name=label, unit=str(da.attrs.get("units", "?")), source=source)


def load_dataset(path: str | Path):
    """Open a netCDF run file fully into memory; a missing or unreadable file raises UsageError."""
    p = Path(path)
    if not str(path) or not p.is_file():
        raise _usage(f"run file {str(path)!r} does not exist or is not a file")
    from ridgedyn.results.io import read_netcdf

    try:
        return read_netcdf(p)
    except Exception as exc:  # h5netcdf/xarray raise many types for a non-netCDF file
        raise _usage(f"{str(p)!r} is not a readable netCDF file ({type(exc).__name__})") from None


def _column_name(cell: str) -> str:
    """``"pressure (Pa)"`` -> ``"pressure"``."""
    return cell.split("(", 1)[0].strip()


def load_csv(path: str | Path, name: str = "value") -> Signal:
    """Read a CSV of ``time`` (s) and one or more value columns (:func:`ridgedyn.files.read_csv`; header and
    comment lines are skipped).

    The value column is the one whose header cell is ``name`` (or ``name (unit)``, which gives the unit); a file of
    one value column is read whatever its header says. A file of several value columns needs a header that names
    ``name``: otherwise it is refused, since taking the first column would analyse another signal under ``name``.
    """
    from ridgedyn.errors import UsageError
    from ridgedyn.files import read_csv

    p = Path(path)
    label = f"signal file {str(path)!r}"
    t = read_csv(p, 2, UsageError, label)
    names = [_column_name(c) for c in t.header]
    col = 1
    if name in names[1:]:
        col = names.index(name, 1)
        if col > 1:
            t = read_csv(p, col + 1, UsageError, label)
    elif len(names) > 2:
        raise _usage(f"{label} has no column {name!r}; its value columns are {', '.join(names[1:])} "
                     f"(choose one with --signal)")
    elif t.width > 2:
        raise _usage(f"{label} has {t.width} columns and no header naming them: name them in a header line "
                     f"(time, then the signals) to choose one with --signal, or keep two columns")
    unit = "?"
    cell = t.header[col] if len(t.header) > col else ""
    if "(" in cell and cell.endswith(")"):
        unit = cell[cell.index("(") + 1:-1]
    bad = t.first_nonfinite(col)
    if bad is not None:
        raise _usage(f"{label}: line {bad[0]} has value {bad[1]}; the values must be finite numbers")
    x, fs, t0 = _uniform(t.data[:, 0], t.data[:, col], str(p))
    return Signal(values=x, fs=fs, t0=t0, name=name, unit=unit, source=str(p))


def load_signal(path: str | Path, name: str = "pressure", select: dict[str, int] | None = None) -> Signal:
    """Load ``name`` from a netCDF run file, or the value column of a ``.csv`` file."""
    p = Path(path)
    if p.suffix.lower() in (".csv", ".txt"):
        return load_csv(p, name=name)
    return from_dataset(load_dataset(p), name, select, source=str(p))
