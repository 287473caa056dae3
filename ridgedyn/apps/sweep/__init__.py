"""Parameter sweeps: grids of configurations, run anywhere, resumable, nothing lost.

A sweep is a base :class:`~ridgedyn.config.Config` plus swept keys
(``friction.mu_static=0.1:0.5:9``, ``loading.indentation=1e-6,2e-6``),
combined full-factorially (default) or pairwise (``zip``). Each point is a
complete configuration; its identity is its :meth:`Config.hash`.

Life of a point:

1. If ``DIR/points/<hash>.nc`` exists, opens, and records that hash, the
   point is finished and is skipped (this is how a re-run resumes).
2. Otherwise the point's runner (``mode``) runs it, in this process, in a
   local worker process or on a Dask worker, and sends back
   ``(dataset, summary)``.
3. The calling process writes ``points/<hash>.nc`` atomically at once
   (dataset + full resolved config + summary as attributes). A point whose
   runner raised gets ``points/<hash>.error.json`` instead (message and
   traceback); it is retried by the next re-run.

At the end every point of the grid is combined into ``DIR/sweep.nc``: one
dimension per swept parameter (``point`` in zip mode, with the parameters as
coordinates along it), the run's own variables on top of them (padded with
NaN where point shapes differ; full-field variables with a ``dof`` dimension
stay in the per-point files), each scalar summary metric as a variable, and
``status`` (0 done, 1 failed), ``error``, ``config_hash``, ``wall_time``.

Runners are looked up in :data:`RUNNERS` (mode name -> ``"module:function"``,
imported lazily, in the worker) or given directly as ``"module:function"``;
a runner is ``fn(cfg) -> (xarray.Dataset, dict)``.
"""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from ridgedyn import interrupts
from ridgedyn.config import Config, ConfigError
from ridgedyn.files import ensure_output_dir
from ridgedyn.results.io import read_netcdf, write_netcdf

from ridgedyn.apps.sweep.grid import (  # noqa: F401  (re-exported: the public sweep API lives here)
    _field_meta, MAX_POINTS, MIN_FREE_PER_POINT, RUNNERS, SweepPoint, build_points, parse_param, register_runner,
    resolve_runner, run_dynamic, run_quasistatic,
)
from ridgedyn.apps.sweep.store import (  # noqa: F401
    PointOutcome, combine_points, error_path, execute_point, is_finished, point_path, save_outcome,
)

_zip = zip

# ----------------------------------------------------------------------------- the sweep

@dataclass
class SweepResult:
    """Counts and locations of a finished sweep.

    Attributes
    ----------
    total, done, skipped, failed : int
        Points in the grid; run now and finished; finished earlier (resumed);
        failed now (their message is in ``errors`` and in ``sweep.nc``).
    path : Path
        ``sweep.nc``.
    errors : dict
        Config hash -> error message of each failed point.
    """

    total: int
    done: int
    skipped: int
    failed: int
    path: Path | None = None
    figure: Path | None = None
    errors: dict = field(default_factory=dict)


def run_sweep(base_cfg: Config, params: Sequence[tuple[str, list]] | Sequence[str], mode: str | Callable,
              out_dir: str | Path, *, zip: bool = False, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, metric: str | None = None,
              batch: bool = False) -> SweepResult:
    """Run (or resume) a sweep and combine it into ``out_dir/sweep.nc``.

    Parameters
    ----------
    base_cfg : Config
        Everything not swept.
    params : list of (key, values) or of ``--param`` strings
    mode : str or callable
        ``"quasistatic"``, ``"dynamic"``, another key of :data:`RUNNERS`, a
        ``"module:function"`` spec, or a runner callable.
    out_dir : path
        Output folder (checked writable before anything runs).
    zip : bool
        Pair the lists element-wise instead of the full factorial.
    workers : int, optional
        Local processes (default all cores; 1 = in this process).
    scheduler : str, optional
        Dask scheduler ``tcp://HOST:PORT`` or ``"local"``.
    progress : bool
        tqdm progress bar on stderr.
    metric : str, optional
        Summary metric of the figure (default: the first numeric one).
    batch : bool
        ``mode = "dynamic"`` only: run the points in this process through
        :func:`ridgedyn.solvers.run.run_batch`, which vmaps the points that differ only in
        non-shape parameters (worth it on an accelerator; on CPU it measured 0.7-0.9x).
    """
    from ridgedyn.apps.sweep.executors import make_executor

    params = [parse_param(p) if isinstance(p, str) else (p[0], list(p[1])) for p in params]
    for key, _ in params:
        _field_meta(key)
    points = build_points(base_cfg, params, zip=zip)
    if not callable(mode) and mode not in RUNNERS and ":" not in str(mode):
        raise ConfigError(f"--mode must be one of {', '.join(sorted(RUNNERS))} or module:function, got {mode!r}")
    runner_arg = mode
    _preflight_points(points, mode, in_process=batch or workers == 1)
    out = ensure_output_dir(out_dir)
    ensure_output_dir(out / "points")
    todo = [p for p in points if not is_finished(out, p)]
    ensure_output_dir(out, min_free_bytes=MIN_FREE_PER_POINT * len(todo))
    skipped = len(points) - len(todo)
    done, errors = 0, {}
    if todo and batch:
        if mode != "dynamic":
            raise ConfigError(f"--batch needs --mode dynamic, got {mode!r}")
        done, errors = _run_batched(out, todo, progress)
    elif todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), disable=not progress, file=sys.stderr, desc="sweep", unit="point")
        with make_executor(workers, scheduler, n_tasks=len(todo)) as ex:
            futures = {}
            for p in todo:
                futures[ex.submit(execute_point, runner_arg, p.config.to_json())] = p
            saved = set()

            def _save(key, fut):
                nonlocal done
                p = futures[key]
                try:
                    outcome = ex.result(fut)
                except Exception as exc:  # the worker itself died (OOM kill, lost node)
                    outcome = PointOutcome(error=f"worker failed: {type(exc).__name__}: {exc}".splitlines()[0])
                save_outcome(out, p, outcome)
                saved.add(key)
                if outcome.error is None:
                    done += 1
                else:
                    errors[p.hash] = outcome.error
                    bar.write(f"point {p.label()} failed: {outcome.error}", file=sys.stderr)
                bar.update(1)

            try:
                for fut, key in ex.as_completed(futures):
                    _save(key, fut)
                    interrupts.check()  # SIGINT swallowed by a finaliser: stop here all the same
            except BaseException:  # Ctrl-C / SIGTERM: keep what has finished, stop the rest
                for key in futures:
                    if key not in saved and ex.is_done(key):
                        try:
                            _save(key, key)
                        except Exception:  # pragma: no cover - best effort while interrupted
                            pass
                ex.cancel_all()
                raise
            finally:
                bar.close()

    ds = combine_points(out, points, [k for k, _ in params], zip=zip)
    ds.attrs.update(sweep_mode=mode if isinstance(mode, str) else getattr(mode, "__qualname__", str(mode)),
                    sweep_params=json.dumps({k: v for k, v in params}, default=str),
                    sweep_zip=int(bool(zip)), n_points=len(points), n_failed=int((ds["status"] != 0).sum()))
    path = write_netcdf(ds, out / "sweep.nc", base_cfg)
    warn_short_stick_phases(ds)
    fig_path = None
    if base_cfg.output.figures:
        from ridgedyn.results.io import save_figure
        from ridgedyn.apps.plots.sweep import main_metric, plot_sweep

        name = metric or main_metric(ds)
        if metric is not None and metric not in ds:
            names = ", ".join(json.loads(ds.attrs["summary_metrics"])) or "none"
            print(f"warning: --metric {metric!r} is not in sweep.nc (summary metrics: {names}); "
                  "plotting the first one", file=sys.stderr)
            name = main_metric(ds)
        if name is not None:
            fig_path = save_figure(plot_sweep(ds, name), out / "sweep.png")
    return SweepResult(total=len(points), done=done, skipped=skipped, failed=len(errors),
                       path=path, figure=fig_path, errors=errors)


#: Stages each built-in mode runs (checked for every point before any point runs).
MODE_STAGES = {"quasistatic": ("mesh", "quasistatic"), "dynamic": ("mesh", "dynamic")}


def _preflight_points(points, mode, in_process: bool) -> None:
    """Refuse the sweep before anything runs if any point's configuration cannot run in ``mode``."""
    from ridgedyn.physics.preflight import preflight

    stages = MODE_STAGES.get(mode) if isinstance(mode, str) else None
    if stages is None:
        return
    if mode == "dynamic" and in_process:
        from ridgedyn.solvers.explicit.setup import require_x64

        require_x64()
    for p in points:
        try:
            preflight(p.config, stages)
        except ConfigError as exc:
            raise ConfigError(f"{exc} (sweep point {p.label()})") from None


def _run_batched(out: Path, todo: list, progress: bool) -> tuple[int, dict]:
    """Run dynamic points through ``run_batch`` (vmapped groups), saving each; a failing batch falls
    back to running its points one by one so that one bad point cannot sink the others."""
    import time

    from ridgedyn.solvers import run as dynamics

    done, errors = 0, {}
    t0 = time.perf_counter()
    try:   # short stick phases are reported once for the sweep (warn_short_stick_phases)
        datasets = dynamics.run_batch([p.config for p in todo], progress=progress, warn_stick=False)
    except Exception:
        datasets = None
    wall = (time.perf_counter() - t0) / len(todo)
    for i, p in enumerate(todo):
        if datasets is not None and not int(datasets[i].attrs.get("complete", 1)):
            # one rule with the unbatched path: a blow-up is a failed point (retried on a re-run)
            outcome = PointOutcome(error=f"NumericalBlowUp: {datasets[i].attrs.get('blowup', 'numerical blow-up')}",
                                   wall_time=wall)
        elif datasets is not None:
            outcome = PointOutcome(datasets[i], dynamics.summarize(datasets[i]), wall_time=wall)
        else:
            outcome = execute_point("dynamic", p.config.to_json())
        save_outcome(out, p, outcome)
        if outcome.error is None:
            done += 1
        else:
            errors[p.hash] = outcome.error
            print(f"point {p.label()} failed: {outcome.error}", file=sys.stderr)
    return done, errors


def warn_short_stick_phases(ds) -> None:
    """One :class:`~ridgedyn.solvers.resolution.StickResolutionWarning` for the points of a combined sweep
    (``sweep.nc``) whose stick phases are too short for their time step to resolve
    (:func:`ridgedyn.solvers.resolution.unresolved`, on each point's summary metrics)."""
    import warnings

    import numpy as np

    from ridgedyn.solvers.resolution import STICK_PHASE_MIN_STEPS, StickResolutionWarning, unresolved

    if "stick_phase_steps" not in ds or "stick_fraction" not in ds:
        return
    steps = np.asarray(ds["stick_phase_steps"].values, float)
    short = unresolved(steps, ds["stick_fraction"].values)
    if short.any():
        warnings.warn(StickResolutionWarning(
            f"{int(short.sum())} of {int(np.isfinite(steps).sum())} sweep points have stick phases shorter than "
            f"{STICK_PHASE_MIN_STEPS:g} time steps (the shortest {np.nanmin(steps[short]):.3g}; stick_phase_steps in "
            f"sweep.nc): their stick fraction, slip events and stick-slip content depend on the step. Halve "
            f"dynamic.modal_dt (or dynamic.dt) to see how much"), stacklevel=3)


def load_point(out_dir: str | Path, h: str):
    """The finished dataset of one point (with its ``summary`` attribute decoded into ``.summary``)."""
    return read_netcdf(point_path(Path(out_dir), h))
