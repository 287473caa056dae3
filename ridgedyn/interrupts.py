"""Ctrl-C that cannot be lost: SIGINT is recorded as well as raised.

Python raises ``KeyboardInterrupt`` at the next bytecode of the main thread, which
may be inside a finaliser (a ``__del__`` or weakref callback); there it is printed
as "Exception ignored" and swallowed, and a long loop would run on. The handler
installed by :func:`handle_sigint` also sets a flag, and long loops call
:func:`check` at safe points (between sweep points), which raises again.
"""
from __future__ import annotations

import signal
from contextlib import contextmanager

_requested = False


def _on_sigint(signum, frame):
    global _requested
    _requested = True
    raise KeyboardInterrupt


def requested() -> bool:
    """Whether SIGINT arrived since :func:`handle_sigint` was entered."""
    return _requested


def check() -> None:
    """Raise ``KeyboardInterrupt`` if SIGINT arrived (even if the first raise was swallowed)."""
    if _requested:
        raise KeyboardInterrupt


@contextmanager
def handle_sigint():
    """Install the recording SIGINT handler for the duration of the block (main thread only)."""
    global _requested
    _requested = False
    old = signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
