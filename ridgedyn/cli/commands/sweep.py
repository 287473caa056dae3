"""``ridgedyn sweep``: run a parameter grid in parallel (local processes or Dask), resumable.

Exit status: 0 when every point finished, 1 when at least one point failed
(how many is printed on stderr and recorded as ``n_failed`` in ``sweep.nc``),
2 for bad input (before anything runs), 130/143 when interrupted (finished
points are kept; re-running the same command resumes). The status cannot
carry the count itself: 2, 130 and 143 already have meanings and statuses
are taken modulo 256.
"""
from __future__ import annotations

from ridgedyn.cli.commands.common import add_config_args, config_from_args


def register(sub) -> None:
    p = sub.add_parser("sweep", help="run a parameter sweep (full factorial or --zip), resumable",
                       description="Run every combination of the --param values. Re-running the same "
                                   "command skips finished points (by config hash).")
    add_config_args(p, output="sweep")
    p.add_argument("--param", action="append", default=[], metavar="SECTION.KEY=VALUES",
                   help="swept key: start:stop:count (inclusive linspace) or a,b,c (repeatable)")
    p.add_argument("--mode", default="quasistatic", metavar="MODE",
                   help="quasistatic (default), dynamic, or module:function returning (Dataset, summary dict)")
    p.add_argument("--zip", action="store_true", help="pair the --param lists element-wise (equal lengths)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: all cores; 1 = in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler tcp://HOST:PORT, or 'local' to start a LocalCluster")
    p.add_argument("--metric", default=None, help="summary metric of the figure (default: the first)")
    p.add_argument("--batch", action="store_true",
                   help="dynamic mode: vmap points that differ only in non-shape parameters (in this process)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from ridgedyn.config import ConfigError
    from ridgedyn.apps.sweep import run_sweep

    if args.workers is not None and not 1 <= args.workers <= 4096:
        raise ConfigError(f"--workers must be in [1, 4096], got {args.workers}")
    cfg = config_from_args(args)
    res = run_sweep(cfg, list(args.param), args.mode, args.output, zip=args.zip, workers=args.workers,
                    scheduler=args.scheduler, progress=not args.no_progress, metric=args.metric, batch=args.batch)
    print(f"{res.total} points: {res.done} run, {res.skipped} already finished (skipped), {res.failed} failed")
    print(f"wrote {res.path}" + (f" and {res.figure}" if res.figure else ""))
    if res.failed:
        print(f"{res.failed} of {res.total} sweep points failed (messages in {res.path}, variable 'error'); "
              "re-run the same command to retry them", file=sys.stderr)
        return 1
    return 0
