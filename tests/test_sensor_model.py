"""BioTac-like channel: output rate, pass-band gain within 0.5 dB of the specification, stop band, bad specs."""
import numpy as np
import pytest

from ridgedyn.analysis import spectra
from ridgedyn.config import ConfigError, load_config
from ridgedyn.analysis.sensor_model import SensorSpec, apply_sensor

FS = 20000.0


def _amplitude(y, rate, f, skip):
    """Least-squares amplitude of the f-Hz component of y after `skip` seconds."""
    t = np.arange(y.size) / rate
    m = t >= skip
    A = np.column_stack([np.sin(2 * np.pi * f * t[m]), np.cos(2 * np.pi * f * t[m])])
    c, *_ = np.linalg.lstsq(A, y[m], rcond=None)
    return float(np.hypot(*c))


def test_output_rate_and_length():
    spec = SensorSpec()
    y, rate = apply_sensor(np.zeros(20000), FS, spec)
    assert rate == pytest.approx(2200.0, rel=1e-12)
    assert y.size == 2200


@pytest.mark.parametrize("f", [20.0, 40.0, 100.0, 250.0, 500.0, 800.0, 950.0])
def test_pass_band_gain_within_half_db_of_spec(f):
    spec = SensorSpec()
    t = np.arange(int(1.0 * FS)) / FS
    x = 3.0 * np.sin(2 * np.pi * f * t + 0.4)
    y, rate = apply_sensor(x, FS, spec)
    g_meas = 20 * np.log10(_amplitude(y, rate, f, skip=0.4) / 3.0)
    g_spec = 20 * np.log10(spec.gain(f)[0])
    assert abs(g_meas - g_spec) < 0.5
    if 40.0 <= f <= 500.0:  # nominal flat pass band: unit gain within 0.5 dB
        assert abs(g_meas) < 0.5


def test_band_edges_are_minus_3_db():
    spec = SensorSpec()
    g = 20 * np.log10(spec.gain([spec.band_low, spec.band_high]))
    np.testing.assert_allclose(g, -3.01, atol=0.05)


def test_stop_band_and_dc_rejected():
    spec = SensorSpec()
    t = np.arange(int(0.5 * FS)) / FS
    y, rate = apply_sensor(np.sin(2 * np.pi * 3000 * t), FS, spec)  # above the 1100 Hz output Nyquist
    assert np.sqrt(np.mean(y[int(0.2 * rate):] ** 2)) < 0.01
    y, _ = apply_sensor(np.full(10000, 5000.0), FS, spec)
    assert np.max(np.abs(y)) < 1e-9


def test_bad_specs_raise():
    with pytest.raises(ConfigError, match="sensor_band_high"):
        SensorSpec(rate=2200.0, band_high=1200.0)
    with pytest.raises(ConfigError, match="sensor_band_low"):
        SensorSpec(band_low=2000.0, band_high=1000.0)


def test_analyze_with_sensor():
    cfg = load_config(overrides={"spectrum.sensor": "biotac"}).spectrum
    t = np.arange(int(0.5 * FS)) / FS
    x = np.sin(2 * np.pi * 250 * t) + 0.5 * np.sin(2 * np.pi * 4000 * t)  # 4 kHz removed by the channel
    r = spectra.analyze(x, FS, cfg)
    assert r["fs"] == pytest.approx(2200.0)
    assert r["peak_frequency"] == pytest.approx(250.0, abs=1.0)
    assert r["band_power"] == pytest.approx(0.5, rel=0.05)  # includes the ~1/10 s start-up transient
    bad = load_config(overrides={"spectrum.sensor": "biotac", "spectrum.band_high": 2000.0}).spectrum
    with pytest.raises(ConfigError, match="Nyquist"):
        spectra.analyze(x, FS, bad)


def test_a_signal_sampled_below_the_channel_band_warns():
    """A 1 kHz record upsampled to 2.2 kHz has nothing in 500-1000 Hz: said, not shown as a silent channel."""
    from ridgedyn.analysis.sensor_model import SensorBandWarning

    t = np.arange(2000) / 1000.0
    with pytest.warns(SensorBandWarning, match=r"Nyquist frequency \(500 Hz, sampled at 1000 Hz\) is below"):
        y, rate = apply_sensor(np.sin(2 * np.pi * 100 * t), 1000.0, SensorSpec())
    assert rate == pytest.approx(2200.0)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", SensorBandWarning)
        apply_sensor(np.sin(2 * np.pi * 100 * t), 2000.0, SensorSpec())        # Nyquist 1000 Hz: the whole band
