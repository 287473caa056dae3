"""FFT engine selection: pyfftw as the ``scipy.fft`` backend, scipy's own FFT as the fallback.

Every spectral routine of ridgedyn (and every ``scipy.signal`` routine it calls:
``welch``, ``spectrogram``, ``resample_poly``...) goes through ``scipy.fft``.
:func:`fft_engine` installs ``pyfftw.interfaces.scipy_fft`` as that module's
backend for the duration of a ``with`` block, with pyfftw's plan cache enabled
and ``threads`` FFT workers, so those routines run on FFTW without any change
to their code. If pyfftw cannot be imported (missing wheel, broken FFTW
library) the block runs on scipy's own pocketfft and a
:class:`FFTEngineWarning` says so once per process.

Both engines compute the same discrete Fourier transform; their results agree
to rounding (tested to 1e-10 relative on the PSDs ridgedyn computes).
"""
from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator

import scipy.fft

#: Engine names accepted by :func:`fft_engine`.
ENGINES = ("pyfftw", "scipy")

_state = {"active": "scipy", "warned": False}


class FFTEngineWarning(RuntimeWarning):
    """pyfftw was requested but could not be loaded; scipy's FFT is used instead."""


def _load_pyfftw():
    """Import pyfftw's scipy.fft interface and enable its plan cache (raises ImportError/OSError)."""
    import pyfftw.interfaces.cache
    import pyfftw.interfaces.scipy_fft as backend

    pyfftw.interfaces.cache.enable()
    pyfftw.interfaces.cache.set_keepalive_time(30.0)
    return backend


def pyfftw_available() -> bool:
    """True when pyfftw's scipy.fft interface can be imported."""
    try:
        _load_pyfftw()
    except (ImportError, OSError):
        return False
    return True


def active_engine() -> str:
    """Name of the engine the current ``with fft_engine(...)`` block runs on (``"scipy"`` outside one)."""
    return _state["active"]


@contextlib.contextmanager
def fft_engine(name: str = "pyfftw", threads: int = 1) -> Iterator[str]:
    """Run the enclosed ``scipy.fft`` / ``scipy.signal`` calls on the chosen FFT engine.

    Parameters
    ----------
    name
        ``"pyfftw"`` (FFTW through ``pyfftw.interfaces.scipy_fft``, plan cache
        on) or ``"scipy"`` (scipy's built-in pocketfft).
    threads
        Number of FFT worker threads (``scipy.fft.set_workers``; pyfftw reads it
        as its thread count), >= 1.

    Yields
    ------
    str
        The engine actually in use (``"scipy"`` when pyfftw could not load).

    Raises
    ------
    ConfigError
        Unknown engine name or ``threads < 1``.
    """
    from ridgedyn.config import ConfigError

    if name not in ENGINES:
        raise ConfigError(f"FFT engine must be one of {', '.join(ENGINES)}, got {name!r}")
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ConfigError(f"spectrum.threads must be an integer in [1, 256], got {threads!r}")
    backend = None
    if name == "pyfftw":
        try:
            backend = _load_pyfftw()
        except (ImportError, OSError) as exc:
            if not _state["warned"]:
                warnings.warn(f"pyfftw could not be loaded ({exc}); using scipy's own FFT", FFTEngineWarning,
                              stacklevel=3)
                _state["warned"] = True
    used = "pyfftw" if backend is not None else "scipy"
    previous = _state["active"]
    with contextlib.ExitStack() as stack:
        stack.enter_context(scipy.fft.set_workers(threads))
        if backend is not None:
            stack.enter_context(scipy.fft.set_backend(backend, only=False))
        else:
            stack.enter_context(scipy.fft.set_backend("scipy", only=True))
        _state["active"] = used
        try:
            yield used
        finally:
            _state["active"] = previous
