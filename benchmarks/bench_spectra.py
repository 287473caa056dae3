"""Benchmark: FFT engines side by side (pyfftw as the scipy.fft backend, scipy's pocketfft, numpy.fft).

Prints wall times (median of repeats) of a real FFT and of a full Welch PSD on
signals the dynamic runs produce (20 kHz sample rate, 0.05-5 s), and checks the
engines agree. Run: ``python benchmarks/bench_spectra.py [--threads N] [--repeat R]``.
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import scipy.fft
import scipy.signal

from ridgedyn.analysis.fft import fft_engine, pyfftw_available


def _time(fn, repeat):
    fn()  # warm-up (plans, caches)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args(argv)
    print(f"pyfftw available: {pyfftw_available()}; threads = {a.threads}")
    rng = np.random.default_rng(0)
    print(f"{'case':<34}{'numpy.fft':>12}{'scipy':>12}{'pyfftw':>12}  max rel diff")
    for n in (1000, 4096, 100_000, 1_000_003):
        x = rng.standard_normal(n)
        t_np = _time(lambda: np.fft.rfft(x), a.repeat)
        res = {}
        for eng in ("scipy", "pyfftw"):
            with fft_engine(eng, a.threads):
                res[eng] = (_time(lambda: scipy.fft.rfft(x), a.repeat), scipy.fft.rfft(x))
        diff = np.max(np.abs(res["pyfftw"][1] - res["scipy"][1])) / np.max(np.abs(res["scipy"][1]))
        print(f"{'rfft n=' + str(n):<34}{t_np * 1e3:>10.3f}ms{res['scipy'][0] * 1e3:>10.3f}ms"
              f"{res['pyfftw'][0] * 1e3:>10.3f}ms  {diff:.1e}")
    fs = 20000.0
    for dur in (0.05, 0.5, 5.0):
        x = rng.standard_normal(int(dur * fs))
        nper = max(int(2 * x.size // 9), int(np.ceil(4 * fs / 60)))
        nper = min(nper, x.size)
        res = {}
        for eng in ("scipy", "pyfftw"):
            with fft_engine(eng, a.threads):
                res[eng] = (_time(lambda: scipy.signal.welch(x, fs, nperseg=nper), a.repeat),
                            scipy.signal.welch(x, fs, nperseg=nper)[1])
        diff = np.max(np.abs(res["pyfftw"][1] - res["scipy"][1])) / np.max(res["scipy"][1])
        print(f"{f'welch {dur:g} s @ 20 kHz (nper {nper})':<34}{'-':>12}{res['scipy'][0] * 1e3:>10.3f}ms"
              f"{res['pyfftw'][0] * 1e3:>10.3f}ms  {diff:.1e}")


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_spectra", "FFT engines and spectra")
