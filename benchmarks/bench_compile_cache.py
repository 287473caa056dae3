"""The command line's persistent compilation cache: a whole command with an empty cache against a filled one.

Each command runs as a new process (``python -m ridgedyn ...``), in turn cold (an empty
``JAX_COMPILATION_CACHE_DIR``, every program compiled) and warm (the folder a first, uncounted run filled), with the
modal solver's modes read from one mode cache in both, so that the pair differs only in compilation. The ratio is
taken pair by pair; the median is printed with the spread.

    python benchmarks/bench_compile_cache.py [--rounds 2] [--commands dynamic,run] [--write-docs]

About 3 min on a 2-core machine with the default two rounds.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: the commands timed: the main job's dynamic stage alone, and the whole main job
COMMANDS = {
    "dynamic": ["dynamic", "--preset", "fingertip_section", "--no-progress"],
    "run": ["run", "--no-progress"],
}


def _timed(args: list[str], out: Path, cache: Path, xla: Path) -> float:
    env = dict(os.environ, RIDGEDYN_CACHE_DIR=str(cache), JAX_COMPILATION_CACHE_DIR=str(xla))
    env.pop("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", None)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "ridgedyn", *args, "-o", str(out)], env=env, capture_output=True,
                          text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return wall


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2, help="cold/warm pairs per command")
    ap.add_argument("--commands", default="dynamic,run", help=f"which of {', '.join(COMMANDS)}")
    a = ap.parse_args(argv)
    names = [c for c in a.commands.split(",") if c]
    for c in names:
        if c not in COMMANDS:
            raise SystemExit(f"--commands: {c!r} is not one of {', '.join(COMMANDS)}")
    with tempfile.TemporaryDirectory(prefix="ridgedyn-bench-cc-") as tmp:
        root = Path(tmp)
        cache, warm = root / "cache", root / "xla-warm"
        for name in names:
            args = COMMANDS[name]
            first = _timed(args, root / "out", cache, warm)   # fills the mode cache and the warm folder
            entries = list(warm.iterdir())
            print(f"ridgedyn {' '.join(args)}: first run {first:.1f} s (modes computed if not cached); "
                  f"compiled programs now in the cache: {len(entries)}, {sum(p.stat().st_size for p in entries) / 1e6:.1f} MB")
            cold_t, warm_t = [], []
            for k in range(a.rounds):
                cold_t.append(_timed(args, root / "out", cache, root / f"xla-cold-{name}-{k}"))
                warm_t.append(_timed(args, root / "out", cache, warm))
                print(f"  round {k + 1}: cold {cold_t[-1]:.1f} s, warm {warm_t[-1]:.1f} s, ratio {cold_t[-1] / warm_t[-1]:.2f}")
            ratios = np.array(cold_t) / np.array(warm_t)
            print(f"  median: cold {np.median(cold_t):.1f} s, warm {np.median(warm_t):.1f} s; cold / warm "
                  f"{np.median(ratios):.2f}x (pairs {ratios.min():.2f}-{ratios.max():.2f}); "
                  f"saved {np.median(cold_t) - np.median(warm_t):.1f} s a run")


if __name__ == "__main__":
    import _report
    _report.run(main, "bench_compile_cache", "Persistent compilation cache")
