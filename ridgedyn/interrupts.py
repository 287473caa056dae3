"""Ctrl-C that cannot be lost: SIGINT is recorded as well as raised.

Python raises ``KeyboardInterrupt`` at the next bytecode of the main thread, which
may be inside a finaliser (a ``__del__`` or weakref callback); there it is printed
as "Exception ignored" and swallowed, and a long loop would run on. The handler
installed by :func:`handle_sigint` also sets a flag, and long loops call
:func:`check` at safe points (between sweep points), which raises again.
Short critical sections (writing a result file) run under :func:`deferred`: a SIGINT
arriving there is recorded and raised when the section ends, so it can neither
leave a half-built file object behind nor drop a result that has already arrived.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

_requested = False   # SIGINT seen since handle_sigint() was entered
_pending = False     # SIGINT seen inside the current deferred() block


def _on_sigint(signum, frame):
    global _requested
    _requested = True
    raise KeyboardInterrupt


def _record_only(signum, frame):
    global _requested, _pending
    _requested = True
    _pending = True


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
        _requested = False  # a recorded signal belongs to this block only


@contextmanager
def deferred():
    """Hold SIGINT off for the block; if it arrived meanwhile, raise ``KeyboardInterrupt`` at the end.

    Outside the main thread (where handlers cannot be changed) the block runs unprotected.
    Nested use is allowed: only the outermost block installs and restores the handler.
    """
    global _pending
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is _record_only:
        yield
        return
    old = signal.signal(signal.SIGINT, _record_only)
    _pending = False
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        arrived, _pending = _pending, False
    if arrived and old is not signal.SIG_IGN:
        raise KeyboardInterrupt
