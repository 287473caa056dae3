"""Sweep storage: running one point, atomic per-point files, resume checks, combining into ``sweep.nc``."""
from __future__ import annotations

import json
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ridgedyn import interrupts
from ridgedyn.errors import RunInterrupted
from ridgedyn.files import write_json

from ridgedyn.results.io import read_netcdf, write_netcdf


from ridgedyn.apps.sweep.grid import SweepPoint, resolve_runner

_zip = zip

@dataclass
class PointOutcome:
    """What a worker sends back for one point."""

    dataset: Any = None
    summary: dict | None = None
    error: str | None = None
    traceback: str | None = None
    wall_time: float = float("nan")


def execute_point(mode, config_json: str) -> PointOutcome:
    """Run one point in a worker (any process); never raises for a failing run.

    Parameters
    ----------
    mode : str or callable
        Runner name, ``"module:function"`` or a picklable callable.
    config_json : str
        The point's resolved configuration (:meth:`Config.to_json`).
    """
    from ridgedyn.config import from_dict

    t0 = time.perf_counter()
    try:
        cfg = from_dict(json.loads(config_json))
        runner = resolve_runner(mode)
        ds, summary = runner(cfg)
        return PointOutcome(ds, dict(summary or {}), wall_time=time.perf_counter() - t0)
    except RunInterrupted as exc:  # a signal, not a failed point: stop the sweep as the signal would
        interrupts.raise_for(exc.signum)
    except Exception as exc:  # the point fails, the sweep goes on
        return PointOutcome(error=f"{type(exc).__name__}: {exc}".splitlines()[0][:2000],
                            traceback=traceback.format_exc(), wall_time=time.perf_counter() - t0)


def point_path(out_dir: Path, h: str) -> Path:
    return Path(out_dir) / "points" / f"{h}.nc"


def error_path(out_dir: Path, h: str) -> Path:
    return Path(out_dir) / "points" / f"{h}.error.json"


def is_finished(out_dir: Path, point: SweepPoint) -> bool:
    """True when the point's file exists, is readable and records the point's config hash."""
    import xarray as xr

    p = point_path(out_dir, point.hash)
    if not p.is_file():
        return False
    try:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            return ds.attrs.get("config_hash") == point.hash and ds.attrs.get("sweep_status") == "done"
    except Exception:  # unreadable: run it again
        return False


def _summary_json(summary: dict) -> str:
    from ridgedyn.files import _jsonable

    return json.dumps(_jsonable(summary))  # insertion order: the first metric is the main one


def save_outcome(out_dir: Path, point: SweepPoint, outcome: PointOutcome) -> None:
    """Write one point's result (or its error) atomically under ``out_dir/points``."""
    import xarray as xr

    if outcome.error is None:
        ds = outcome.dataset if outcome.dataset is not None else xr.Dataset()
        try:
            write_netcdf(ds, point_path(out_dir, point.hash), point.config,
                         sweep_status="done", sweep_point=json.dumps(point.values, sort_keys=True, default=str),
                         summary=_summary_json(outcome.summary or {}), wall_time=repr(float(outcome.wall_time)))
        except (TypeError, ValueError, AttributeError) as exc:  # not storable as netCDF: the point fails
            outcome.error = f"result could not be saved as netCDF: {type(exc).__name__}: {exc}".splitlines()[0]
            outcome.traceback = traceback.format_exc()
        else:
            error_path(out_dir, point.hash).unlink(missing_ok=True)
            return
    if outcome.error is not None:
        write_json(error_path(out_dir, point.hash),
                   {"point": point.values, "config_hash": point.hash, "error": outcome.error,
                    "traceback": outcome.traceback, "wall_time": outcome.wall_time}, point.config)


# ----------------------------------------------------------------------------- combination

def _read_record(out: Path, p: SweepPoint):
    """(dataset or None, summary, status, error, wall time) of a point, from its files."""
    if is_finished(out, p):
        ds = read_netcdf(point_path(out, p.hash))
        try:
            summary = json.loads(ds.attrs.get("summary", "{}"))
        except ValueError:
            summary = {}
        return ds, summary, 0, "", float(ds.attrs.get("wall_time", "nan"))
    e = error_path(out, p.hash)
    try:
        rec = json.loads(e.read_text())
        wall = rec.get("wall_time")
        return None, {}, 1, str(rec.get("error") or "failed"), float("nan") if wall is None else float(wall)
    except (OSError, ValueError):
        return None, {}, 1, "not run (the sweep was interrupted before this point finished)", float("nan")


def _fill_for(dtype: np.dtype):
    k = dtype.kind
    if k in "US":
        return np.dtype(str), ""
    if k == "M":
        return dtype, np.datetime64("NaT")
    if k == "m":
        return dtype, np.timedelta64("NaT")
    if k == "c":
        return np.dtype(complex), np.nan
    if k in "biuf":
        return np.dtype(float), np.nan
    return np.dtype(str), ""


def _stack(values: list, flat: list[int], grid_shape: tuple, dims_own: tuple):
    """Stack per-point arrays (None where absent) into grid_shape + max own shape."""
    present = [np.asarray(v) for v in values if v is not None]
    own_shape = tuple(max(a.shape[d] for a in present) for d in range(present[0].ndim))
    dtype, fill = _fill_for(present[0].dtype)
    if (present[0].dtype.kind in "biu" and len(present) == len(values)
            and all(a.shape == own_shape and a.dtype == present[0].dtype for a in present)):
        dtype, fill = present[0].dtype, 0  # nothing to pad: keep integers (e.g. contact states) integer
    out = np.full((int(np.prod(grid_shape)),) + own_shape, fill, dtype=dtype)
    for v, i in _zip(values, flat):
        if v is None:
            continue
        a = np.asarray(v)
        if a.dtype.kind in "US" or dtype.kind == "U":
            a = a.astype(str)
        out[(i,) + tuple(slice(0, n) for n in a.shape)] = a
    return out.reshape(grid_shape + own_shape)


def combine_points(out_dir: str | Path, points: Sequence[SweepPoint], keys: Sequence[str], zip: bool = False):
    """Combine every point of a grid (finished or not) into one ``xarray.Dataset``.

    Returns
    -------
    xarray.Dataset
        Dimensions: one per key (``point`` in zip mode) + each run's own
        dimensions (padded with NaN / "" where points differ in length).
        Variables: the runs' variables without a ``dof`` dimension (a
        coordinate that differs between points becomes a variable), each
        scalar summary metric, ``summary_json``, ``status`` (0 done,
        1 failed), ``error``, ``config_hash``, ``wall_time`` (s).
    """
    import xarray as xr

    out = Path(out_dir)
    keys = list(keys)
    if zip:
        grid_dims = ("point",)
        grid_shape = (len(points),)
        flat = [p.index[0] for p in points]
        grid_coords = {"point": ("point", np.arange(len(points)))}
        for k in keys:
            grid_coords[k] = ("point", [p.values[k] for p in sorted(points, key=lambda q: q.index)])
    else:
        grid_dims = tuple(keys)
        grid_shape = tuple(max(p.index[j] for p in points) + 1 for j in range(len(keys)))
        flat = [int(np.ravel_multi_index(p.index, grid_shape)) for p in points]
        grid_coords = {}
        for j, k in enumerate(keys):
            vals = [None] * grid_shape[j]
            for p in points:
                vals[p.index[j]] = p.values[k]
            grid_coords[k] = (k, vals)

    records = [_read_record(out, p) for p in points]
    datasets = [r[0] for r in records]
    vars_out: dict[str, tuple] = {}
    coords_out: dict[str, tuple] = dict(grid_coords)
    names: dict[str, Any] = {}
    for ds in datasets:
        if ds is None:
            continue
        for name, var in ds.variables.items():
            if "dof" in var.dims or name in grid_dims or set(var.dims) & set(grid_dims):
                continue
            names.setdefault(name, var)
    for name, first in names.items():
        vals = [ds[name].values if ds is not None and name in ds.variables
                and ds[name].dims == first.dims else None for ds in datasets]
        present = [v for v in vals if v is not None]
        is_coord = any(ds is not None and name in ds.coords for ds in datasets)
        same = (len(present) == sum(d is not None for d in datasets)
                and all(v.shape == present[0].shape and np.array_equal(v, present[0]) for v in present))
        if is_coord and same:
            coords_out[name] = (first.dims, present[0], dict(first.attrs))
        else:
            vars_out[name] = (grid_dims + tuple(first.dims), _stack(vals, flat, grid_shape, first.dims),
                              dict(first.attrs))

    metrics: list[str] = []
    for _, summary, *_ in records:
        for k, v in summary.items():
            if isinstance(v, (bool, int, float, np.number)) and k not in metrics:
                metrics.append(k)
    metric_names = []
    for k in metrics:
        name = k if k not in vars_out and k not in coords_out else f"summary_{k}"
        col = [float(r[1][k]) if isinstance(r[1].get(k), (bool, int, float, np.number)) else np.nan
               for r in records]
        vars_out[name] = (grid_dims, _stack([np.asarray(c) for c in col], flat, grid_shape, ()),
                          {"long_name": f"summary metric {k}"})
        metric_names.append(name)

    def _grid(vals, dtype):
        a = np.empty(int(np.prod(grid_shape)), dtype=dtype)
        a[flat] = vals
        return a.reshape(grid_shape)

    vars_out["status"] = (grid_dims, _grid([r[2] for r in records], np.int8),
                          {"flag_values": [0, 1], "flag_meanings": "done failed"})
    vars_out["error"] = (grid_dims, _grid([r[3] for r in records], object).astype(str),
                         {"long_name": "error message of a failed point"})
    vars_out["config_hash"] = (grid_dims, _grid([p.hash for p in points], object).astype(str), {})
    vars_out["wall_time"] = (grid_dims, _grid([r[4] for r in records], float), {"units": "s"})
    vars_out["summary_json"] = (grid_dims, _grid([_summary_json(r[1]) for r in records], object).astype(str), {})
    ds = xr.Dataset(vars_out, coords=coords_out)
    ds.attrs.update(sweep_dims=json.dumps(list(grid_dims)), summary_metrics=json.dumps(metric_names))
    return ds

