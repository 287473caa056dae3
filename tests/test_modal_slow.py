"""Modal solver against the explicit one, and its convergence in dt and in the cutoff (slow tier).

The configuration: 4 flat-topped ridges in surface contact on the default mesh, a sine grating of the
ridge period (1 um amplitude) at 40 mm/s, 0.1 s, static 0.4 / kinetic 0.2 friction (stick-slip), the
default Rayleigh damping. Measured (docs/theory/modal.md): explicit band power 265.1 Pa^2, strongest
pressure peak 5367 Hz, Fn 0.2058 N, Ft 0.04011 N, stick fraction 0.093.
"""
import numpy as np
import pytest

from ridgedyn.analysis.spectra import band_power, psd
from ridgedyn.config import INCH, load_config
from ridgedyn.solvers.run import run_dynamic, summarize

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("modal_cache")]

GRATING = {"geometry.n_ridges": 4, "surface.kind": "sine", "surface.amplitude": 1e-6, "surface.wavelength": INCH / 64,
           "scan.velocity": 0.04, "dynamic.duration": 0.1, "loading.ramp_time": 2e-3, "scan.ramp_time": 1e-3,
           "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2}


def _metrics(**over):
    cfg = load_config(preset="dynamic", overrides={**GRATING, **over})
    ds = run_dynamic(cfg, progress=False)
    t = ds["time"].values
    p = ds["pressure"].values[t >= cfg.loading.ramp_time + cfg.scan.ramp_time]
    f, P = psd(p - p.mean(), float(ds.attrs["sample_rate"]), band_low=60.0, engine="scipy")
    s = summarize(ds)
    return dict(band=band_power(f, P, 60.0, 500.0), peak=int(np.argmax(P * (f > 20))), fn=s["mean_normal_force"],
                ft=s["mean_friction_force"], stick=s["stick_fraction"], ds=ds)


@pytest.fixture(scope="module")
def explicit():
    return _metrics(**{"dynamic.solver": "explicit"})


@pytest.fixture(scope="module")
def modal():
    return _metrics(**{"dynamic.solver": "modal"})


def test_modal_matches_explicit_on_a_sine_grating(explicit, modal):
    e, m = explicit, modal
    assert abs(m["band"] / e["band"] - 1) < 0.05          # measured +0.1 % (dt 6.25 us; +0.27 % at 3.125 us)
    assert m["peak"] == e["peak"]                         # 5367 Hz, the same Welch bin
    assert abs(m["fn"] / e["fn"] - 1) < 0.01              # measured -0.2 %
    assert abs(m["ft"] / e["ft"] - 1) < 0.01              # measured +0.9 %
    assert abs(m["stick"] - e["stick"]) < 0.05            # measured -0.013
    assert float(m["ds"]["solver_residual"].max()) < 1e-9 * e["fn"]


def test_band_power_converges_in_dt_and_in_the_cutoff(modal):
    """Halving dt from the default, and doubling the cutoff, each change the band power by less than 2 %
    (measured: dt 6.25 -> 3.125 us +0.2 %; cutoff 20 -> 40 kHz -0.6 % at 3.125 us)."""
    half = _metrics(**{"dynamic.solver": "modal", "dynamic.modal_dt": 3.125e-6})
    double = _metrics(**{"dynamic.solver": "modal", "dynamic.modal_cutoff": 40000.0})
    assert abs(half["band"] / modal["band"] - 1) < 0.02
    assert abs(double["band"] / modal["band"] - 1) < 0.02


def test_modal_matches_explicit_through_a_reversal(explicit):
    """The same grating with the scan reversed half-way (the mean friction force then nearly cancels: it is
    compared against the friction magnitude of the one-way run)."""
    over = {"scan.profile": "reverse"}
    e = _metrics(**{"dynamic.solver": "explicit", **over})
    m = _metrics(**{"dynamic.solver": "modal", **over})
    assert abs(m["band"] / e["band"] - 1) < 0.05          # measured -1.4 %
    assert m["peak"] == e["peak"]
    assert abs(m["fn"] / e["fn"] - 1) < 0.01              # measured +0.15 %
    assert abs(m["ft"] - e["ft"]) < 0.01 * explicit["ft"]  # measured 6e-6 N against 0.040 N
    assert abs(m["stick"] - e["stick"]) < 0.05            # measured -0.006


def test_modal_matches_explicit_with_the_prony_skin():
    """The same grating on the viscoelastic skin (Prony series, no Rayleigh term), 0.5 s. With almost no
    loss at high frequency the stick-slip phases of the two solvers drift apart, and a record's 60-500 Hz
    band power scatters with its length (0.1 s: about 10 %; 0.25 s: -4.5 / -5.2 % at dt 3.125 / 6.25 us).
    Over 0.5 s each solver is converged (modal: 85.85 / 85.70 / 86.78 Pa^2 at dt 3.125 / 6.25 / 12.5 us,
    85.51 / 85.73 at 10 / 40 kHz; explicit: 90.02 / 90.09 at its step and half of it), and what is left is
    a systematic -4.8 % of the modal band against the explicit one: the explicit solver's nearly
    lossless mesh modes above the modal cutoff (the next test damps them). This test keeps it from growing."""
    over = {"material.model": "prony", "dynamic.damping_ratio": 0.0, "dynamic.duration": 0.5}
    e = _metrics(**{"dynamic.solver": "explicit", **over})
    m = _metrics(**{"dynamic.solver": "modal", **over})
    assert abs(m["band"] / e["band"] - 1) < 0.05          # measured -4.8 %
    assert m["peak"] == e["peak"]                         # 399 Hz
    assert abs(m["fn"] / e["fn"] - 1) < 0.01              # measured -0.14 %
    assert abs(m["ft"] / e["ft"] - 1) < 0.01              # measured -0.13 %
    assert abs(m["stick"] - e["stick"]) < 0.05            # measured -0.004
    visc = lambda r: float(r["ds"]["viscous_dissipated"].values[-1])  # noqa: E731
    assert abs(visc(m) / visc(e) - 1) < 0.15              # measured -5.2 %: the initial impact excites modes above the cutoff


def test_modal_matches_explicit_with_the_prony_skin_and_damped_mesh_modes():
    """The Prony comparison above with the mesh modes above the cutoff damped (Rayleigh anchored at 1 Hz
    and 100 kHz: ratio 2 % at 100 kHz, 1.3e-4 at 400 Hz). The -4.8 % gap closes to +0.06 % (measured:
    explicit 87.40, modal 87.46 Pa^2; at ratios 0.5 % and 5 % -1.5 % and +1.0 %, the scatter of this
    record's band under small changes), which places the gap in the modes the modal solver keeps
    quasi-static (docs/theory/modal.md)."""
    over = {"material.model": "prony", "dynamic.damping_ratio": 0.02, "dynamic.damping_f1": 1.0,
            "dynamic.damping_f2": 1e5, "dynamic.duration": 0.5}
    e = _metrics(**{"dynamic.solver": "explicit", **over})
    m = _metrics(**{"dynamic.solver": "modal", **over})
    assert abs(m["band"] / e["band"] - 1) < 0.02          # measured +0.06 %
    assert m["peak"] == e["peak"]                         # 399 Hz
    assert abs(m["fn"] / e["fn"] - 1) < 0.01              # measured -0.12 %
    assert abs(m["ft"] / e["ft"] - 1) < 0.02              # measured +1.0 %
    assert abs(m["stick"] - e["stick"]) < 0.05            # measured -0.006


def test_modal_matches_explicit_on_the_prony_skin_over_a_fluid_core():
    """The grating on the viscoelastic skin floating on the fluid core (pressure: the fluid's), 0.25 s."""
    over = {"material.model": "prony", "dynamic.damping_ratio": 0.0, "dynamic.duration": 0.25, "core.model": "fluid"}
    e = _metrics(**{"dynamic.solver": "explicit", **over})
    m = _metrics(**{"dynamic.solver": "modal", **over})
    assert abs(m["band"] / e["band"] - 1) < 0.05          # measured -0.18 %
    assert m["peak"] == e["peak"]                         # 105 Hz: the grating's v / period
    assert abs(m["fn"] / e["fn"] - 1) < 0.01              # measured -0.11 %
    assert abs(m["ft"] / e["ft"] - 1) < 0.01              # measured -0.19 %
    assert abs(m["stick"] - e["stick"]) < 0.05            # measured -0.001
    assert float(m["ds"]["solver_residual"].max()) < 1e-9 * e["fn"]


def _whole_fingertip_per_step(dt):
    from scipy.signal import welch

    from ridgedyn.analysis.stick_slip import stick_episodes
    from ridgedyn.physics.contact import STICK

    cfg = load_config(preset="fingertip", overrides={"dynamic.modal_dt": dt, "dynamic.sample_rate": 1.0 / dt,
                                                     "dynamic.duration": 0.04, "dynamic.chunk_samples": 2000})
    ds = run_dynamic(cfg, progress=False)
    m = ds["time"].values > 0.025
    states = ds["contact_state"].values[m]
    F = ds["friction_force"].values[m]
    f, P = welch(F - F.mean(), 1.0 / dt, nperseg=2048)
    return stick_episodes(states, 1.0 / dt), float((states == STICK).sum() / (states > 0).sum()), float(f[np.argmax(P * (f > 1000))])


def test_the_whole_fingertips_sticking_nodes_ride_a_10khz_cycle_that_the_step_resolves():
    """docs/studies-fingertip.md, section 6: on the whole ``fingertip`` preset (25-40 ms, sampled at every step)
    the nodes that stick ride a stick-slip cycle of 97.3 / 96.1 us (mean episode + median gap) at dt 6.25 /
    3.125 us, the friction force's strongest line above 1 kHz at 10.3 kHz in both; its stick phase is 3.57 /
    7.77 steps (22.3 / 24.3 us), and the stick fraction 0.116 / 0.151 rises as the step resolves it."""
    (e1, s1, f1), (e2, s2, f2) = _whole_fingertip_per_step(6.25e-6), _whole_fingertip_per_step(3.125e-6)
    for e, f in ((e1, f1), (e2, f2)):
        assert 90e-6 < e.cycle < 105e-6                   # the same cycle in time, not in steps
        assert abs(f - 10.3e3) < 0.3e3
        assert 18e-6 < e.mean_duration < 28e-6
    assert e2.lengths.mean() > 1.8 * e1.lengths.mean()    # the stick phase in steps doubles with the steps
    assert s2 > 1.15 * s1                                 # and the stick fraction is not converged
