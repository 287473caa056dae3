"""Keep a long-lived process clear of the kernel's memory-map limit: release JAX's compiled programs when crowded.

Every compiled XLA executable holds memory maps, and JAX's jit caches keep each one alive for reuse. A dynamic run
on a new mesh or contact set compiles its chunk loop afresh. On the 2-core development VM that added 840-1000
maps a modal run (the ``dynamic`` preset at 4-7 ridges) and 560 an explicit one. Linux refuses a process more
than ``vm.max_map_count`` maps (65 530 by default), and XLA then crashes inside the next compilation with a
segfault, not an error. A script or sweep worker that runs some 70 differently shaped runs in one process reaches
that limit; the test suite's workers did, at 64 322.

:func:`release_if_crowded` runs before each dynamic run. When the process holds more than :data:`MAP_FRACTION`
of its limit, it drops every compiled program (``jax.clear_caches``), so that later runs recompile what they need.
A process that repeats one shape, such as a parameter sweep at a fixed mesh, never gets there and keeps its
programs. Elsewhere than Linux (no ``/proc``) it does nothing.
"""
from __future__ import annotations

import gc
from pathlib import Path

__all__ = ["MAP_FRACTION", "map_usage", "release", "release_if_crowded"]

#: the share of ``vm.max_map_count`` above which :func:`release_if_crowded` releases the compiled programs: half,
#: so that the programs of one large run (a few thousand maps) always fit after it
MAP_FRACTION = 0.5


def map_usage() -> tuple[int, int] | None:
    """``(maps, limit)``: this process's memory maps and the kernel's ``vm.max_map_count``; None without ``/proc``."""
    try:
        limit = int(Path("/proc/sys/vm/max_map_count").read_text())
        with open("/proc/self/maps", "rb") as f:
            maps = sum(1 for _ in f)
    except (OSError, ValueError):
        return None
    return maps, limit


def release_if_crowded(fraction: float = MAP_FRACTION) -> bool:
    """Drop every compiled JAX program when this process holds more than ``fraction`` of its memory-map limit.

    Returns
    -------
    bool
        Whether the programs were released.
    """
    usage = map_usage()
    if usage is None or usage[0] <= fraction * usage[1]:
        return False
    release()
    return True


def release() -> None:
    """Drop every compiled JAX program (``jax.clear_caches``) and collect what held them, unmapping their memory."""
    import jax

    jax.clear_caches()
    gc.collect()
