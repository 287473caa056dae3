"""FFT engine: pyfftw really runs under scipy.fft/scipy.signal, both engines agree to 1e-10, scipy fallback warns."""
import numpy as np
import pytest
import scipy.fft
import scipy.signal

from ridgedyn.analysis import fft as rfft_mod
from ridgedyn.analysis import spectra
from ridgedyn.config import ConfigError

pyfftw_if = pytest.importorskip("pyfftw.interfaces.scipy_fft")


def _signal(n=6000, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 20000.0
    return np.sin(2 * np.pi * 217 * t) + 0.3 * rng.standard_normal(n)


def test_pyfftw_backend_is_dispatched_to(monkeypatch):
    calls = []
    impl = pyfftw_if._implemented
    orig = impl[scipy.fft.rfft]

    def counting(*a, **k):
        calls.append(1)
        return orig(*a, **k)

    monkeypatch.setitem(impl, scipy.fft.rfft, counting)
    with rfft_mod.fft_engine("pyfftw") as used:
        assert used == "pyfftw" and rfft_mod.active_engine() == "pyfftw"
        scipy.signal.welch(_signal(), fs=20000.0, nperseg=512)
    assert calls, "scipy.signal.welch did not reach pyfftw's rfft"
    calls.clear()
    with rfft_mod.fft_engine("scipy") as used:
        assert used == "scipy"
        scipy.signal.welch(_signal(), fs=20000.0, nperseg=512)
    assert not calls
    assert rfft_mod.active_engine() == "scipy"


@pytest.mark.parametrize("n", [1024, 6000, 4099])  # power of two, composite, prime
def test_engines_agree_to_1e_10(n):
    x = _signal(n)
    with rfft_mod.fft_engine("pyfftw"):
        a = scipy.fft.rfft(x)
    with rfft_mod.fft_engine("scipy"):
        b = scipy.fft.rfft(x)
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
    fa, pa = spectra.psd(x, 20000.0, engine="pyfftw")
    fb, pb = spectra.psd(x, 20000.0, engine="scipy")
    np.testing.assert_array_equal(fa, fb)
    assert np.max(np.abs(pa - pb)) <= 1e-10 * np.max(pb)


def test_threads_setting():
    x = _signal(8192)
    with rfft_mod.fft_engine("pyfftw", threads=2):
        assert scipy.fft.get_workers() == 2
        a = scipy.fft.rfft(x)
    with rfft_mod.fft_engine("scipy"):
        b = scipy.fft.rfft(x)
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))


def test_fallback_to_scipy_with_warning(monkeypatch):
    def broken():
        raise ImportError("simulated: libfftw3 missing")

    monkeypatch.setattr(rfft_mod, "_load_pyfftw", broken)
    monkeypatch.setitem(rfft_mod._state, "warned", False)
    x = _signal()
    with pytest.warns(rfft_mod.FFTEngineWarning, match="scipy's own FFT"):
        with rfft_mod.fft_engine("pyfftw") as used:
            assert used == "scipy"
            f, p = scipy.signal.welch(x, fs=20000.0, nperseg=512)
    f2, p2 = scipy.signal.welch(x, fs=20000.0, nperseg=512)
    np.testing.assert_allclose(p, p2, rtol=1e-12)
    assert not rfft_mod.pyfftw_available()


def test_bad_engine_or_threads():
    with pytest.raises(ConfigError, match="engine"):
        with rfft_mod.fft_engine("mkl"):
            pass
    with pytest.raises(ConfigError, match="threads"):
        with rfft_mod.fft_engine("pyfftw", threads=0):
            pass
