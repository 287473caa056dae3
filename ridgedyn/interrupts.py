"""The one signal-handling mechanism of ridgedyn: SIGINT and SIGTERM that cannot be lost.

Three ways to meet a signal, for three kinds of code:

- :func:`handle_signals` (the command line, around a whole command): SIGINT raises
  ``KeyboardInterrupt`` and SIGTERM raises :class:`Terminated` in the main thread, and both are
  *recorded*. Python raises at the next bytecode, which may be inside a finaliser (a ``__del__``
  or weakref callback); there the exception is printed as "Exception ignored" and swallowed, and
  a long loop would run on. Long loops therefore call :func:`check` at safe points (between sweep
  points), which raises again.
- :func:`polling` (a time loop that must stop at a clean point, e.g. between jitted chunks): a
  signal is only recorded; the loop asks :func:`received` and stops by itself (writing its
  checkpoint first). :func:`raise_for` later turns the recorded signal into the exception
  :func:`handle_signals` would have raised.
- :func:`deferred` (short critical sections, e.g. writing a result file): a signal arriving in
  the block is recorded and raised when the block ends, so it can neither leave a half-built file
  behind nor drop a result that has already arrived.

Outside the main thread (where handlers cannot be installed) every block runs unprotected.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "SIGNALS", "handle_signals", "handle_sigint", "polling", "deferred", "requested",
           "received", "check", "raise_for"]

#: The signals this module handles.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Terminated(BaseException):
    """SIGTERM, raised like ``KeyboardInterrupt`` is for SIGINT (a ``BaseException``: ``except Exception`` lets it pass)."""


_received: int | None = None   # first signal seen since handle_signals() / polling() was entered
_pending: int | None = None    # signal seen inside the current deferred() block


def _exception(signum: int) -> BaseException:
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def raise_for(signum: int) -> None:
    """Raise what a signal ``signum`` raises under :func:`handle_signals` (``KeyboardInterrupt`` / :class:`Terminated`)."""
    raise _exception(signum)


def _raise_and_record(signum, frame):
    global _received
    if _received is None:
        _received = signum
    raise _exception(signum)


def _record(signum, frame):
    global _received
    if _received is None:
        _received = signum


def _record_pending(signum, frame):
    global _received, _pending
    if _received is None:
        _received = signum
    if _pending is None:
        _pending = signum


def requested() -> bool:
    """Whether SIGINT or SIGTERM arrived since the enclosing :func:`handle_signals` / :func:`polling` began."""
    return _received is not None


def received() -> int | None:
    """The first signal (``signal.SIGINT`` / ``signal.SIGTERM``) recorded since the block began, else None."""
    return _received


def check() -> None:
    """Raise ``KeyboardInterrupt`` / :class:`Terminated` if a signal arrived (even if the first raise was swallowed)."""
    if _received is not None:
        raise_for(_received)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _ours(handler) -> bool:
    return handler in (_raise_and_record, _record, _record_pending)


def _forget_unless_enclosed(old_sigint, saved) -> None:
    """On leaving a block: a signal recorded in it stays visible to an enclosing block of this module; else it is forgotten."""
    global _received
    if not _ours(old_sigint):
        _received = saved


@contextmanager
def _installed(handler):
    """Install ``handler`` for :data:`SIGNALS` for the block; restore the previous handlers after it."""
    if not _in_main_thread():
        yield
        return
    saved = _received
    old = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _forget_unless_enclosed(old[signal.SIGINT], saved)


@contextmanager
def handle_signals():
    """Raise-and-record handlers for SIGINT (``KeyboardInterrupt``) and SIGTERM (:class:`Terminated`) for the block."""
    with _installed(_raise_and_record):
        yield


#: Former name of :func:`handle_signals` (it now handles SIGTERM too).
handle_sigint = handle_signals


@contextmanager
def polling():
    """Record SIGINT/SIGTERM without raising for the block; the code inside polls :func:`received`.

    A signal recorded here stays recorded for an enclosing :func:`handle_signals`, so
    :func:`check` there still raises.
    """
    with _installed(_record):
        yield


@contextmanager
def deferred():
    """Hold SIGINT/SIGTERM off for the block; a signal that arrived meanwhile is delivered when it ends.

    Nested use is allowed: only the outermost block installs and restores the handlers. Inside
    :func:`polling` the block changes nothing (signals are only recorded there anyway).
    """
    global _pending
    if not _in_main_thread() or signal.getsignal(signal.SIGINT) in (_record_pending, _record):
        yield
        return
    saved = _received
    old = {s: signal.signal(s, _record_pending) for s in SIGNALS}
    _pending = None
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        arrived, _pending = _pending, None
        _forget_unless_enclosed(old[signal.SIGINT], saved)
    if arrived is not None:
        signal.raise_signal(arrived)  # delivered now, to the handler that was in place (ignored if SIG_IGN)
