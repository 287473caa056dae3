"""Where sweep points run: in this process, in local worker processes, or on a Dask cluster.

All three executors share one small interface so that :mod:`ridgedyn.apps.sweep`
does not care which is used::

    with make_executor(workers=4) as ex:
        futures = {ex.submit(fn, *args): key for key in ...}
        for fut in ex.as_completed(futures):
            outcome = ex.result(fut)      # raises if the *worker* died

``fn`` and its arguments must be picklable for the process and Dask
executors (module-level functions and plain data). Worker processes are
started with the ``spawn`` method: JAX (imported by the solvers) is
multi-threaded and must not be forked.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from typing import Any, Callable, Iterable, Iterator


def default_workers() -> int:
    """Number of CPU cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class _Done:
    """A finished in-process 'future'."""

    def __init__(self, fn, args):
        self._exc = None
        self._value = None
        try:
            self._value = fn(*args)
        except Exception as exc:  # KeyboardInterrupt/SystemExit propagate at once
            self._exc = exc

    def result(self):
        if self._exc is not None:
            raise self._exc
        return self._value


class SerialExecutor:
    """Run every point in this process, one after the other (``workers=1``).

    The work is done lazily in :meth:`as_completed`, so each result is handed
    back (and written) as soon as it exists.
    """

    name = "serial"

    def __init__(self):
        self._pending: dict[int, tuple[Callable, tuple]] = {}

    def submit(self, fn: Callable, *args: Any):
        token = len(self._pending)
        self._pending[token] = (fn, args)
        return token

    def as_completed(self, futures: Iterable) -> Iterator:
        for token in list(futures):
            fn, args = self._pending.pop(token)
            yield _Done(fn, args), token

    def result(self, done):
        return done.result()

    def is_done(self, token) -> bool:
        return False

    def cancel_all(self) -> None:
        self._pending.clear()

    def close(self) -> None:
        self._pending.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ProcessExecutor:
    """Local worker processes (``concurrent.futures`` with the ``spawn`` start method)."""

    name = "processes"

    def __init__(self, workers: int):
        self.workers = int(workers)
        self._pool = cf.ProcessPoolExecutor(max_workers=self.workers,
                                            mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn: Callable, *args: Any):
        return self._pool.submit(fn, *args)

    def as_completed(self, futures: Iterable) -> Iterator:
        for fut in cf.as_completed(list(futures)):
            yield fut, fut

    def result(self, fut):
        return fut.result()

    def is_done(self, fut) -> bool:
        return fut.done() and not fut.cancelled()

    def cancel_all(self) -> None:
        """Drop queued points and stop the running ones now (an interrupt must not wait for them)."""
        procs = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            if proc.is_alive():
                proc.terminate()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if exc[0] is not None:
            self.cancel_all()
        self.close()


class DaskExecutor:
    """A Dask ``distributed`` cluster.

    Parameters
    ----------
    scheduler : str
        ``tcp://HOST:PORT`` of a running ``dask scheduler`` (whose ``dask
        worker`` processes do the work), or ``"local"`` to start a
        ``LocalCluster`` of ``workers`` single-threaded processes on 127.0.0.1
        for the duration of the sweep.
    workers : int, optional
        Worker processes of the local cluster (default: all cores).
    timeout : float
        Seconds to wait for the scheduler to answer (s).
    """

    name = "dask"

    def __init__(self, scheduler: str, workers: int | None = None, timeout: float = 30.0):
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - dask is a declared extra
            from ridgedyn.errors import UsageError
            raise UsageError(f"--scheduler needs dask[distributed] (pip install 'dask[distributed]'): {exc}") from None
        self._cluster = None
        if scheduler == "local":
            self._cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                                         processes=True, host="127.0.0.1", dashboard_address=None)
            address = self._cluster.scheduler_address
        else:
            address = scheduler
        try:
            self._client = Client(address, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            if self._cluster is not None:
                self._cluster.close()
            from ridgedyn.errors import UsageError
            raise UsageError(f"--scheduler {scheduler!r}: cannot connect to the Dask scheduler: {exc}") from None
        self.address = address
        self._futures: list = []

    def submit(self, fn: Callable, *args: Any):
        fut = self._client.submit(fn, *args, pure=False)
        self._futures.append(fut)
        return fut

    def as_completed(self, futures: Iterable) -> Iterator:
        from distributed import as_completed

        for fut in as_completed(list(futures)):
            yield fut, fut

    def result(self, fut):
        return fut.result()

    def is_done(self, fut) -> bool:
        return fut.status == "finished"

    def cancel_all(self) -> None:
        self._client.cancel(self._futures)

    def close(self) -> None:
        try:
            self._client.close()
        finally:
            if self._cluster is not None:
                self._cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def make_executor(workers: int | None = None, scheduler: str | None = None, n_tasks: int | None = None):
    """Pick the executor for a sweep.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default: all cores). ``1`` runs in this process.
    scheduler : str, optional
        Dask scheduler address or ``"local"``; overrides local processes.
    n_tasks : int, optional
        Number of points to run; never start more local processes than this.
    """
    if scheduler:
        return DaskExecutor(scheduler, workers)
    n = default_workers() if workers is None else int(workers)
    if n_tasks is not None:
        n = min(n, max(1, n_tasks))
    return SerialExecutor() if n <= 1 else ProcessExecutor(n)
