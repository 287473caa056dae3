"""Spectral module: Parseval, agreement with scipy.signal.welch, peaks, band edges, centroid, Pacinian curve."""
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings, strategies as st

from ridgedyn.analysis import pacinian, spectra
from ridgedyn.config import ConfigError, load_config

FS = 20000.0


def tone(f0, amp=1.0, dur=0.2, fs=FS, phase=0.3):
    t = np.arange(int(round(dur * fs))) / fs
    return amp * np.sin(2 * np.pi * f0 * t + phase)


@pytest.mark.parametrize("window", ["hann", "hamming", "blackman"])
@pytest.mark.parametrize("f0", [137.3, 251.0, 433.7])
def test_parseval_sinusoid_band_power_within_1_percent(window, f0):
    amp = 2.5
    f, P = spectra.psd(tone(f0, amp), FS, window=window)
    expected = amp ** 2 / 2  # mean square of a sinusoid, Pa^2
    assert spectra.band_power(f, P, 60, 500) == pytest.approx(expected, rel=0.01)
    assert spectra.total_power(f, P) == pytest.approx(expected, rel=0.01)


def test_parseval_exact_for_boxcar_segments():
    """Boxcar, no overlap, segments tiling the record: sum(P) df is exactly the mean segment variance."""
    x = np.random.default_rng(1).standard_normal(4000) * 3 + 7
    f, P = spectra.psd(x, FS, window="boxcar", segment_duration=500 / FS, overlap=0.0)
    seg_var = np.mean([np.var(s) for s in x.reshape(8, 500)])
    assert spectra.total_power(f, P) == pytest.approx(seg_var, rel=1e-12)
    assert spectra.band_power(f, P, 0, FS / 2) == pytest.approx(seg_var, rel=1e-12)


@pytest.mark.parametrize("window", ["hann", "boxcar", "blackman"])
def test_matches_scipy_welch(window):
    x = np.random.default_rng(2).standard_normal(3000) + tone(300, 1.0, dur=3000 / FS)
    nper = spectra.welch_segment(x.size, FS, 0.0, 60.0)
    f, P = spectra.psd(x, FS, window=window, overlap=0.5)
    f2, P2 = scipy.signal.welch(x, fs=FS, window=window, nperseg=nper, noverlap=nper // 2)
    np.testing.assert_allclose(f, f2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(P, P2, rtol=1e-10, atol=0)


def test_two_tone_peaks_found():
    f1, f2 = 183.0, 731.0
    x = tone(f1, 1.0, dur=0.5) + tone(f2, 0.3, dur=0.5, phase=1.1)
    x = x + 1e-3 * np.random.default_rng(3).standard_normal(x.size)
    f, P = spectra.psd(x, FS)
    df = f[1] - f[0]
    peaks = spectra.find_peaks(f, P, n=5, prominence_db=20)
    assert len(peaks) >= 2
    assert abs(peaks[0]["frequency"] - f1) < 0.25 * df
    assert abs(peaks[1]["frequency"] - f2) < 0.25 * df
    assert peaks[0]["psd"] > peaks[1]["psd"]


def test_harmonics_of_a_sawtooth_like_signal():
    f0 = 120.0
    x = sum(tone(k * f0, 1.0 / k, dur=0.5, phase=0.1 * k) for k in range(1, 6))
    f, P = spectra.psd(x, FS)
    h = spectra.harmonics(f, P, f0, n_max=5)
    assert [e["order"] for e in h] == [1, 2, 3, 4, 5]
    for e in h:
        assert e["power"] == pytest.approx(0.5 / e["order"] ** 2, rel=0.02)
        assert e["contrast"] > 100 and e["is_peak"]


def test_band_edges_honoured():
    f, P = spectra.psd(tone(400.0, 1.0, dur=0.5), FS)
    inside = spectra.band_power(f, P, 60, 500)
    outside = spectra.band_power(f, P, 500, 2000) + spectra.band_power(f, P, 0, 60)
    assert inside == pytest.approx(0.5, rel=0.01)
    assert outside < 1e-4 * inside


@settings(max_examples=40, deadline=None)
@given(lo=st.floats(0, 9000), width=st.floats(1e-3, 1000), level=st.floats(1e-6, 1e3))
def test_flat_psd_band_power_is_level_times_width(lo, width, level):
    """Fractional edge cells: a flat PSD integrates to level * (hi - lo) for any band inside (0, Nyquist)."""
    f = np.linspace(0, FS / 2, 801)
    P = np.full_like(f, level)
    hi = min(lo + width, FS / 2 - 1e-6)
    if hi <= lo:
        return
    df = f[1] - f[0]
    # the open end cells add half a cell when the band touches 0 or Nyquist
    extra = (df / 2 if lo <= 0 else 0.0)
    assert spectra.band_power(f, P, lo, hi) == pytest.approx(level * (hi - lo + extra), rel=1e-9, abs=1e-12 * level)


@settings(max_examples=30, deadline=None)
@given(a=st.floats(0, 3000), b=st.floats(0, 3000), c=st.floats(0, 3000))
def test_band_power_additive(a, b, c):
    lo, mid, hi = sorted([a, b, c])
    if not (lo < mid < hi):
        return
    f, P = spectra.psd(np.random.default_rng(4).standard_normal(2000), FS)
    tot = spectra.band_power(f, P, lo, hi)
    assert spectra.band_power(f, P, lo, mid) + spectra.band_power(f, P, mid, hi) == pytest.approx(tot, rel=1e-10)


def test_band_beyond_nyquist_raises():
    with pytest.raises(ConfigError, match="Nyquist"):
        spectra.check_band(60, 20000, FS)
    cfg = load_config(overrides={"spectrum.band_high": 15000.0}).spectrum
    with pytest.raises(ConfigError, match="spectrum.band_high"):
        spectra.analyze(tone(200), FS, cfg)


def test_spectral_centroid():
    f, P = spectra.psd(tone(300.0, dur=0.5) + tone(700.0, dur=0.5, phase=2.0), FS)
    assert spectra.spectral_centroid(f, P) == pytest.approx(500.0, rel=0.01)
    assert spectra.spectral_centroid(f, P, (60, 500)) == pytest.approx(300.0, rel=0.01)


def test_auto_segment_rules():
    # long record: ~8 half-overlapping segments
    assert spectra.welch_segment(90000, FS, 0.0, 60.0) == 20000
    # short record: resolution first (>= 4/band_low s), clipped at the record
    assert spectra.welch_segment(1000, FS, 0.0, 60.0) == 1000
    assert spectra.welch_segment(5000, FS, 0.0, 60.0) == int(np.ceil(4 * FS / 60))  # 2n/9 = 1111 < 1334
    assert spectra.welch_segment(20000, FS, 0.01, 60.0) == 200


def test_analyze_reports_required_fields_in_si():
    cfg = load_config().spectrum
    x = 1000.0 + tone(250.0, 2.0, dur=0.3)  # Pa: static offset + 2 Pa tone at the Pacinian best frequency
    r = spectra.analyze(x, FS, cfg, unit="Pa", ridge_frequency=250.0)
    for k in ("peak_frequency", "band_power", "total_power", "band_fraction", "spectral_centroid"):
        assert np.isfinite(r[k])
    assert r["units"]["power"] == "Pa^2" and r["units"]["psd"] == "Pa^2/Hz"
    assert r["peak_frequency"] == pytest.approx(250.0, abs=0.5)
    assert r["band_power"] == pytest.approx(2.0, rel=0.01)
    assert 0.99 < r["band_fraction"] <= 1.0
    assert r["mean"] == pytest.approx(1000.0, rel=1e-3)
    assert r["ridge_line_power"] == pytest.approx(2.0, rel=0.01)
    # the Pacinian weighting is 1 at its best frequency (250 Hz)
    assert r["pacinian_weighted_power"] == pytest.approx(2.0, rel=0.02)
    lo, hi = r["pacinian_weighted_power_bounds"]
    assert lo <= r["pacinian_weighted_power"] <= hi
    assert r["receptor_bands"]["pacinian"]["power"] == pytest.approx(r["band_power"])


def test_start_time_cuts_the_transient():
    cfg = load_config(overrides={"spectrum.start_time": 0.1}).spectrum
    x = np.concatenate([np.linspace(0, 50, 2000), 50 + tone(300.0, 1.0, dur=0.3)])
    r = spectra.analyze(x, FS, cfg)
    assert r["n_samples"] == x.size - 2000
    assert r["total_power"] == pytest.approx(0.5, rel=0.01)


def test_pacinian_curve_shape():
    c = pacinian.DEFAULT
    f = np.geomspace(10, 5000, 2001)
    w = pacinian.weight(f)
    assert f[np.argmax(w)] == pytest.approx(c.f_best, rel=0.01)
    assert pacinian.weight(c.f_best) == pytest.approx(1.0)
    assert pacinian.threshold(c.f_best) == pytest.approx(c.d_best)
    # low-frequency asymptote: -6 a dB per octave (a = 2: -12 dB/octave)
    d = pacinian.threshold_db(np.array([5.0, 10.0]))
    assert d[0] - d[1] == pytest.approx(6.02 * c.slope_low, abs=0.1)
    # documented +20 dB points (61 and 729 Hz)
    assert pacinian.threshold_db(61.255) - pacinian.threshold_db(c.f_best) == pytest.approx(20.0, abs=0.01)
    assert pacinian.threshold_db(729.28) - pacinian.threshold_db(c.f_best) == pytest.approx(20.0, abs=0.01)
    assert pacinian.weight(0.0) == 0.0
    lo, hi = pacinian.weight_bounds(f)
    assert np.all(lo <= w + 1e-15) and np.all(w <= hi + 1e-15)


def test_bad_inputs_raise():
    with pytest.raises(ConfigError, match="window"):
        spectra.psd(tone(100), FS, window="kaiser")
    with pytest.raises(ConfigError, match="one-dimensional"):
        spectra.psd(np.zeros((10, 2)), FS)
    from ridgedyn.errors import UsageError
    with pytest.raises(UsageError, match="NaN"):
        spectra.psd(np.array([1.0, np.nan] * 10), FS)
    with pytest.raises(UsageError, match="at least 8"):
        spectra.psd(np.ones(5), FS)


def test_a_zero_psd_has_no_peaks_and_no_floating_point_warning():
    """A signal that is identically zero (a contact node that never touches) has a zero PSD: no line, no log of 0."""
    import warnings

    from ridgedyn.analysis.spectra import find_peaks

    f = np.linspace(0.0, 1e4, 101)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert find_peaks(f, np.zeros_like(f)) == []
        assert [p["bin"] for p in find_peaks(f, np.where(np.arange(101) == 40, 1e-20, 0.0))] == [40]


def test_a_band_above_the_spectrum_is_refused_not_counted_as_zero():
    """600-900 Hz of a 1 kHz record had a power of 0, and 60-500 Hz of an 800 Hz one that of 60-400 Hz."""
    f, P = spectra.psd(tone(100.0, 1.0, dur=2.0, fs=1000.0), 1000.0)
    assert f[-1] == 500.0
    assert spectra.band_power(f, P, 60, 500) == pytest.approx(0.5, rel=0.01)            # up to Nyquist: fine
    with pytest.raises(ConfigError, match=r"band high edge must be in \(600, 50[0-9.]*\] Hz .*got 900"):
        spectra.band_power(f, P, 600, 900)
    f8, P8 = spectra.psd(tone(100.0, 1.0, dur=2.0, fs=800.0), 800.0)
    assert f8[-1] < 400.0                                        # an odd segment: the last cell's top is Nyquist
    with pytest.raises(ConfigError, match=r"band high edge must be in \(60, 400\] Hz"):
        spectra.band_power(f8, P8, 60, 500)
    assert spectra.band_power(f8, P8, 60, 400) == pytest.approx(0.5, rel=0.01)
    with pytest.raises(ConfigError, match=r"band low edge must be in \[0, 50\) Hz, got -5"):
        spectra.band_power(f, P, -5, 50)
    h = spectra.harmonics(f, P, 100.0, n_max=5)                  # the 5th harmonic's window ends at Nyquist
    assert [e["order"] for e in h] == [1, 2, 3, 4, 5] and h[0]["power"] == pytest.approx(0.5, rel=0.02)


def test_a_band_the_spectrum_does_not_resolve_warns():
    """A 300 Hz line of power 0.5 beside a 20 Hz one of power 12.5. From 12 ms (df = 83 Hz, the band's 60 Hz edge
    inside the first cell) the 60-500 Hz power came out 0.98, twice the line's, with nothing said: the first cell
    collects the 20 Hz leakage. It warns and reports ``band_resolved`` False; from 0.1 s (df = 15 Hz) it is 0.5014,
    resolved and quiet."""
    import warnings

    fs = 20000.0
    cfg = load_config().spectrum

    def line(T):
        t = np.arange(int(round(T * fs))) / fs
        return np.sin(2 * np.pi * 300 * t) + 5 * np.sin(2 * np.pi * 20 * t)

    with pytest.warns(spectra.BandResolutionWarning, match=r"the band 60-500 Hz is not resolved by a spectrum of "
                                                            r"df = 83.33 Hz .* df <= 60 Hz"):
        short = spectra.analyze(line(0.012), fs, cfg)
    assert not short["band_resolved"] and short["band_power"] > 1.5 * 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("error", spectra.BandResolutionWarning)
        long = spectra.analyze(line(0.1), fs, cfg)
    assert long["band_resolved"] and long["band_power"] == pytest.approx(0.5, rel=0.01)
    # two cells across the band are needed, a low edge of 0 is allowed
    assert spectra.band_resolved(0.0, 30.0, 15.0) and not spectra.band_resolved(0.0, 29.0, 15.0)
    assert spectra.band_resolved(15.0, 45.0, 15.0) and not spectra.band_resolved(14.0, 60.0, 15.0)
