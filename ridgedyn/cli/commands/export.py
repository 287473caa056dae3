"""``ridgedyn export RUN.nc -o DIR``: ParaView time series (XDMF) and an animation of a run's fields."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("export", help="ParaView XDMF time series (displacement, velocity, stress) of a run",
                       description="Needs a run that saved full fields (output.field_rate > 0).")
    p.add_argument("run_file", metavar="RUN.nc", help="netCDF output of a run with field_u (and field_v)")
    p.add_argument("-o", "--output", default="export", metavar="DIR", help="output folder (default: export)")
    p.add_argument("--animate", action="store_true", help="also write an animation of the ridges")
    p.add_argument("--format", default="gif", choices=("gif", "mp4"), help="animation format (mp4 needs ffmpeg)")
    p.add_argument("--magnify", type=float, default=0.0, metavar="F",
                   help="displacement magnification of the animation (0 = automatic)")
    p.add_argument("--fps", type=int, default=15, help="animation frames per second (1..120)")
    p.set_defaults(func=run)


def run(args) -> int:
    import math

    from ridgedyn.errors import UsageError
    from ridgedyn.files import ensure_output_dir

    if not (math.isfinite(args.magnify) and 0 <= args.magnify <= 1e9):
        raise UsageError(f"--magnify must be in [0, 1e9], got {args.magnify!r}")
    if not 1 <= args.fps <= 120:
        raise UsageError(f"--fps must be in [1, 120], got {args.fps}")
    from ridgedyn.results.export import export_run, load_run

    ds, cfg = load_run(args.run_file)
    out = ensure_output_dir(args.output)
    written = export_run(ds, cfg, out)
    if args.animate:
        from ridgedyn.apps.animate import animate_run

        written.append(animate_run(ds, cfg, out / f"animation.{args.format}", magnify=args.magnify or None,
                                   fps=args.fps))
    for p in written:
        print(f"wrote {p}")
    return 0
