"""Verification tier: reduced configurations of the dynamic solver's verification studies, run by CI.

Marker ``verification`` (selected by the default ``python -m pytest -q -n 2``; ``-m verification``
runs the tier alone). Each check is a cut-down version of a full study in ``tests/test_dynamics_slow.py``
(marker ``slow``, a benchmark that CI does not run): fewer ridges and a 40 ms analysis window instead
of 20 ridges and 120 ms. Every band below was set from the value measured at exactly this reduced
configuration (x86-64, float64, recorded in the comments and in docs/verification-tier.md) and checked
against what a regression does to the same quantity, also measured; the numbers printed with ``-s``
are the ones the asserts check.

Shared window: the pressure proxy over the 40 ms after the load (3 ms) and velocity (2 ms) ramps,
one Welch segment (25 Hz bins), the 60-500 Hz band of interest.
"""
import numpy as np
import pytest
from scipy.signal import find_peaks, welch

from ridgedyn.config import INCH, load_config
from ridgedyn.physics.contact import SLIP
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize

pytestmark = pytest.mark.verification

#: Coherent grating at the ridge period (v / wavelength = 100.8 Hz): every ridge sees the same phase and
#: each flat summit spans half a wavelength, so the pressure line at v / wavelength is first order.
VELOCITY, WAVELENGTH = 0.04, INCH / 64
LINE = VELOCITY / WAVELENGTH
COHERENT = {"surface.kind": "sine", "surface.amplitude": 1e-6, "surface.wavelength": WAVELENGTH,
            "scan.velocity": VELOCITY, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2,
            "loading.ramp_time": 3e-3, "scan.ramp_time": 2e-3, "dynamic.duration": 0.045}


def _band(ds, lo=60.0, hi=500.0):
    """(60-500 Hz power of the pressure proxy, frequency of its strongest line in the band, bin width)."""
    t = ds["time"].values
    p = ds["pressure"].values[t >= ds.attrs["steady_from"]]
    fs = ds.attrs["sample_rate"]
    f, P = welch(p - p.mean(), fs=fs, nperseg=min(p.size, int(fs * 0.04)), detrend="linear")
    band = (f >= lo) & (f <= hi)
    pk, _ = find_peaks(P * band)
    top = pk[np.argmax(P[pk])]
    return float(np.trapezoid(P[band], f[band])), float(f[top]), float(f[1] - f[0])


def _stats(ds):
    s = summarize(ds)
    power, peak, df = _band(ds)
    return dict(power=power, peak=peak, df=df, fn=s["mean_normal_force"], ft=s["mean_friction_force"],
                stick=s["stick_fraction"], ndof=int(ds.attrs["ndof"]), dt=float(ds.attrs["dt"]))


def _show(title, a, b):
    print(f"\n{title}: ndof {a['ndof']} / {b['ndof']}, dt {a['dt']:.4g} / {b['dt']:.4g} s; band power "
          f"{a['power']:.5g} / {b['power']:.5g} ({b['power'] / a['power'] - 1:+.2%}); peak {a['peak']:.1f} / "
          f"{b['peak']:.1f} Hz; normal force {a['fn']:.6g} / {b['fn']:.6g} N ({b['fn'] / a['fn'] - 1:+.2%}); "
          f"friction {a['ft']:.6g} / {b['ft']:.6g} N ({b['ft'] / a['ft'] - 1:+.2%}); friction/normal "
          f"{a['ft'] / a['fn']:.4f} / {b['ft'] / b['fn']:.4f}; stick fraction {a['stick']:.4f} / {b['stick']:.4f}")


def test_time_step_convergence():
    """Stick-slip over the coherent grating (dynamic preset, 4 ridges) at the stable dt and at dt/2."""
    cfg = load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": 4})
    su = build_setup(cfg)
    a = _stats(run_dynamic(cfg, setup=su, progress=False))
    b = _stats(run_dynamic(cfg.replace(**{"dynamic.dt": su.dt / 2}), progress=False))
    _show("dt vs dt/2", a, b)
    for x in (a, b):
        assert x["peak"] == pytest.approx(LINE, abs=x["df"])         # the line at v / wavelength
        assert 0.9 * 0.2 < x["ft"] / x["fn"] < 0.2                     # mostly kinetic sliding at mu_k = 0.2
    assert b["power"] == pytest.approx(a["power"], rel=0.04)
    assert b["fn"] == pytest.approx(a["fn"], rel=0.0075)
    assert b["ft"] == pytest.approx(a["ft"], rel=0.01)
    assert b["stick"] == pytest.approx(a["stick"], abs=0.02)


def test_mesh_convergence_of_the_default():
    """The dynamic preset (flat-topped ridges in surface contact, 4 ridges) and one uniform refinement."""
    cfg = load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": 4})
    a = _stats(run_dynamic(cfg, progress=False))
    b = _stats(run_dynamic(cfg.replace(**{"mesh.size": cfg.mesh.size / 2}), progress=False))
    _show("mesh h vs h/2", a, b)
    for x in (a, b):
        assert x["peak"] == pytest.approx(LINE, abs=x["df"])
    assert b["ndof"] > 3.5 * a["ndof"]
    assert b["power"] == pytest.approx(a["power"], rel=0.12)
    assert b["fn"] == pytest.approx(a["fn"], rel=0.03)
    assert b["ft"] == pytest.approx(a["ft"], rel=0.035)


def _slip_intervals(events, n, travel):
    """Slip events per ridge over the steady second half of the travel."""
    m = events.travel >= travel / 2
    return np.bincount(events.ridge[m], minlength=n)


def test_slow_speed_limit_matches_the_quasistatic_coulomb_cascade():
    """v = 0.2 mm/s with heavy damping over 30 um (6 sharp ridges): the mean slip interval per ridge over
    the second half of the travel equals the quasi-static kinetic-Coulomb cascade's (an independent solver)."""
    import quasistatic
    from quasistatic.metrics import slip_events

    n, travel, v = 6, 30e-6, 2e-4
    common = {"geometry.n_ridges": n, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2}
    cq = load_config(preset="dynamic_sharp", overrides={**common, "friction.law": "coulomb", "quasistatic.method": "event",
                                                        "quasistatic.iterations": 400, "quasistatic.step": travel / 400})
    dq = quasistatic.run(cq)
    cd = load_config(preset="dynamic_sharp", overrides={
        **common, "scan.velocity": v, "dynamic.duration": 5e-3 + travel / v, "loading.ramp_time": 3e-3,
        "scan.ramp_time": 2e-3, "dynamic.damping_ratio": 0.3, "dynamic.damping_f1": 300.0, "dynamic.damping_f2": 1e5})
    ds = run_dynamic(cd, progress=False)
    cnt_d = _slip_intervals(slip_events(ds["contact_state"].values == SLIP, ds["surface_position"].values), n, travel)
    cnt_q = _slip_intervals(slip_events(dq["slipped"].values.astype(bool), dq["surface_travel"].values), n, travel)
    lam_q, lam_d = (travel / 2) / cnt_q.mean(), (travel / 2) / cnt_d.mean()
    print(f"\nslip events per ridge over the second half: quasi-static {cnt_q}, dynamic {cnt_d}; mean interval "
          f"{lam_q * 1e6:.4f} / {lam_d * 1e6:.4f} um ({lam_d / lam_q - 1:+.2%})")
    assert cnt_q.min() >= 5                          # a developed cascade on every ridge
    assert lam_d == pytest.approx(lam_q, rel=0.10)
