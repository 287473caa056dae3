"""A texture whose line v / lambda the output samples would alias, or the modal cutoff would miss, is refused."""
import warnings

import numpy as np
import pytest

from cli_capture import run_cli
from ridgedyn.analysis.spectra import psd
from ridgedyn.config import ConfigError, load_config
from ridgedyn.physics import preflight as pf
from ridgedyn.solvers.run import run_dynamic

pytestmark = pytest.mark.usefixtures("modal_cache")

#: a 50 um grating at 0.2 m/s: a line at 4 kHz
GRATING = {"surface.kind": "sine", "surface.wavelength": 50e-6, "surface.amplitude": 1e-6, "scan.velocity": 0.2}


def _cfg(**kw):
    return load_config(preset="fingertip_section", overrides={**GRATING, **kw})


def test_the_line_is_v_over_the_shortest_wavelength():
    assert pf.texture_frequency(_cfg()) == (pytest.approx(4000.0), "surface.wavelength")
    rnd = load_config(preset="fingertip_section", overrides={"scan.velocity": 0.05, "surface.lambda_min": 1e-4})
    assert pf.texture_frequency(rnd) == (pytest.approx(500.0), "surface.lambda_min")
    assert pf.texture_frequency(load_config(preset="dynamic")) is None        # flat


def test_a_sample_rate_below_twice_the_line_is_refused_in_one_line(tmp_path):
    argv = ["dynamic", "--preset", "fingertip_section", *sum((["--set", f"{k}={v}"] for k, v in GRATING.items()), []),
            "--set", "dynamic.sample_rate=5000", "-o", str(tmp_path / "o")]
    rc, out, err = run_cli(argv)
    assert rc == 2 and not (tmp_path / "o" / "dynamic.nc").exists()
    line, = err.strip().splitlines()
    assert line.startswith("config error: dynamic.sample_rate must be at least 8000 Hz")
    assert "aliased at 1000 Hz" in line and "got 5000.0" in line


def test_the_boundary_is_accepted_and_the_modal_cutoff_is_held_to_the_line_too():
    pf.check_texture_frequency(_cfg(**{"dynamic.sample_rate": 8000.0}))          # exactly twice the line
    with pytest.raises(ConfigError, match=r"dynamic.sample_rate must be at least 8000 Hz"):
        pf.check_texture_frequency(_cfg(**{"dynamic.sample_rate": 7999.0}))
    with pytest.raises(ConfigError, match=r"dynamic.modal_cutoff must be at least 4000 Hz .*got 3000.0"):
        pf.check_texture_frequency(_cfg(**{"dynamic.modal_cutoff": 3000.0}))
    pf.check_texture_frequency(_cfg(**{"dynamic.modal_cutoff": 3000.0, "dynamic.solver": "explicit"}))
    rnd = load_config(preset="fingertip_section", overrides={"scan.velocity": 0.2, "surface.lambda_min": 1e-4})
    with pytest.raises(ConfigError, match=r"surface.lambda_min = 0.2 m/s / 0.0001 m = 2000 Hz"):
        pf.check_texture_frequency(rnd.replace(**{"dynamic.sample_rate": 3000.0}))


def test_what_the_refusal_prevents_the_record_shows_the_line_at_the_alias(monkeypatch):
    """With the check off, the grating's 4 kHz line is recorded at 4 kHz at 20 kHz, and at |5 - 4| = 1 kHz at 5 kHz."""
    monkeypatch.setattr(pf, "check_texture_frequency", lambda cfg: None)
    peaks = {}
    for fs in (20000.0, 5000.0):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_dynamic(_cfg(**{"dynamic.sample_rate": fs, "dynamic.duration": 0.03}), progress=False)
        keep = ds["time"].values > 0.01
        f, P = psd(ds["friction_force"].values[keep], fs)
        peaks[fs] = f[np.argmax(P * (f > 200))]
    half_bin = 25.0   # Hz: the 20 ms record's bins are 50 Hz apart
    # the line lies between the bins at 3960 and 4010 Hz: measured 3960 Hz (4010 Hz with the small-slope contact)
    assert abs(peaks[20000.0] - 4000.0) < 2 * half_bin
    # the alias, a plausible line: it falls between two bins (measured 959.6 Hz, and 1010.1 Hz at 0.87 of its power)
    assert abs(peaks[5000.0] - 1000.0) < 2 * half_bin


def _profile(tmp_path, short_amplitude):
    """A 20 mm measured profile from x = -15 mm (the scan moves the surface towards +x): a 2 mm wave of 10 um and a
    50 um one of ``short_amplitude`` (m), in a file of its own."""
    x = -15e-3 + np.arange(20000) * 1e-6
    z = 10e-6 * np.sin(2 * np.pi * x / 2e-3) + short_amplitude * np.sin(2 * np.pi * x / 50e-6)
    p = tmp_path / f"profile_{short_amplitude:g}.csv"
    np.savetxt(p, np.column_stack([x, z]), delimiter=",", header="x,z", comments="")
    return p


def test_the_variance_above_a_frequency_is_that_of_the_waves_above_it():
    x = np.arange(20000) * 1e-6
    z = 10e-6 * np.sin(2 * np.pi * x / 2e-3) + 3e-6 * np.sin(2 * np.pi * x / 50e-6)
    assert pf.variance_above(z, 1e-6, 1.0 / 80e-6) == pytest.approx(9 / 109, rel=1e-3)
    assert pf.variance_above(z, 1e-6, 1.0 / 40e-6) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("n", [20011, 65537])
def test_a_profile_of_prime_length_is_padded_without_changing_its_fraction(n):
    """The periodogram is zero-padded to a fast FFT length (a ten-million-point table of a large prime factor took
    4.2 s unpadded); on profiles of prime length the fraction above k is the unpadded periodogram's (numpy's FFT)
    to 1e-4 absolute (measured 1.4e-6 and 5.4e-5)."""
    import scipy.fft
    assert scipy.fft.next_fast_len(n, real=True) > n              # the padding is exercised
    x = np.arange(n) * 1e-6
    z = 10e-6 * np.sin(2 * np.pi * x / 2e-3) + 3e-6 * np.sin(2 * np.pi * x / 50e-6)
    z = z + 0.3e-6 * np.random.default_rng(1).normal(size=n)
    zc = z - z.mean()
    P = np.abs(np.fft.rfft(zc)) ** 2
    P[1:(n + 1) // 2] *= 2.0
    k = 1.0 / 80e-6
    ref = P[np.fft.rfftfreq(n, 1e-6) > k].sum() / P[1:].sum()
    assert ref == pytest.approx(0.084, abs=1e-3)
    assert abs(pf.variance_above(z, 1e-6, k) - ref) < 1e-4


def test_a_measured_profile_with_content_the_samples_would_alias_is_warned(tmp_path):
    """At 0.2 m/s the 50 um wave is a 4 kHz line: sampled at 5 kHz, 8.3 % of the height variance would alias."""
    path = _profile(tmp_path, 3e-6)
    # 50 ms: 10 mm of travel, inside the profile
    over = {"surface.kind": "file", "surface.file": str(path), "scan.velocity": 0.2, "dynamic.duration": 0.05}
    cfg = load_config(preset="fingertip_section", overrides={**over, "dynamic.sample_rate": 5000.0})
    with pytest.warns(pf.ProfileAliasingWarning, match=r"8.26 % of the profile's height variance .* 8e-05 m"):
        pf.preflight(cfg, ["dynamic"])
    for quiet in (cfg.replace(**{"dynamic.sample_rate": 20000.0}),                 # Nyquist 10 kHz: resolved
                  load_config(preset="fingertip_section", overrides={**over, "surface.file": str(_profile(tmp_path, 0.2e-6)),
                                                                     "dynamic.sample_rate": 5000.0})):   # 0.04 %
        with warnings.catch_warnings():
            warnings.simplefilter("error", pf.ProfileAliasingWarning)
            pf.preflight(quiet, ["dynamic"])
    with pytest.warns(pf.ProfileAliasingWarning, match=r"dynamic.modal_cutoff \(3000 Hz\)"):
        pf.preflight(cfg.replace(**{"dynamic.sample_rate": 20000.0, "dynamic.modal_cutoff": 3000.0}), ["dynamic"])
