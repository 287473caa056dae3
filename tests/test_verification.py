"""Verification tier: reduced configurations of the dynamic solver's verification studies, run by CI.

Marker ``verification`` (selected by the default ``python -m pytest -q -n 2``; ``-m verification``
runs the tier alone). Each check is a cut-down form of a full study in ``tests/test_dynamics_slow.py``
(marker ``slow``: a benchmark that CI does not run): 4 ridges and one 40 ms analysis window instead of
10-20 ridges and 120 ms; the slow-speed limit runs the full study's own configuration (it is cheap);
the mass-scaling band study becomes a modal check (see its docstring for why). Every band was set from
the value measured at exactly this configuration (x86-64, float64; in each docstring and in
docs/verification-tier.md) and from what a regression does to the same quantity, also measured. The
numbers printed (``-s``, or ``-rP`` under xdist) are the ones the asserts check.

Spectral window: the pressure proxy over the 40 ms after the load (3 ms) and velocity (2 ms) ramps,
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
            "loading.ramp_time": 3e-3, "scan.ramp_time": 2e-3, "dynamic.duration": 0.045,
            "dynamic.solver": "explicit"}  # the explicit solver's dt and mesh studies (the modal one's: test_modal*.py)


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
    """Stick-slip over the coherent grating (dynamic preset, 4 ridges) at the stable dt, dt/2 and dt/4.

    Measured (dt, dt/2, dt/4): band power 242.72 / 245.62 / 242.60, normal force 0.204802 / 0.205429 /
    0.204396 N, friction 0.0400593 / 0.0401858 / 0.0400289 N, stick fraction 0.0819 / 0.0876 / 0.0801.
    The step dependence is not monotone (it is the timing of the stick-slip events, not a truncation
    error), so no order is fitted; the bands are about 3x the largest measured pairwise spread (1.2 %,
    0.50 %, 0.39 %, 0.0075). Anchors that do not compare the runs with each other: the strongest line at
    v / wavelength within one 25 Hz bin, and friction / normal force (measured 0.1956 at mu_k = 0.2,
    8 % of the contact samples sticking) in (0.18, 0.2): a friction law that slid at mu_s (about 0.4)
    is far outside it, and a mu_k off by 10 % would be outside too (the measured ratio scaled by 0.9 or
    1.1: 0.176 / 0.215).
    """
    cfg = load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": 4})
    su = build_setup(cfg)
    runs = [_stats(run_dynamic(cfg, setup=su, progress=False))]
    runs += [_stats(run_dynamic(cfg.replace(**{"dynamic.dt": su.dt / k}), progress=False)) for k in (2, 4)]
    _show("dt vs dt/2", runs[0], runs[1])
    _show("dt/2 vs dt/4", runs[1], runs[2])
    for x in runs:
        assert x["peak"] == pytest.approx(LINE, abs=x["df"])         # the line at v / wavelength
        assert 0.9 * 0.2 < x["ft"] / x["fn"] < 0.2                     # mostly kinetic sliding at mu_k = 0.2
    for a, b in ((runs[0], runs[1]), (runs[1], runs[2]), (runs[0], runs[2])):
        assert b["power"] == pytest.approx(a["power"], rel=0.04)
        assert b["fn"] == pytest.approx(a["fn"], rel=0.015)
        assert b["ft"] == pytest.approx(a["ft"], rel=0.012)
        assert b["stick"] == pytest.approx(a["stick"], abs=0.02)


#: Point contact at the sharp apexes: the configuration known not to converge in amplitude.
SHARP = {"geometry.ridge_profile": "triangle", "contact.nodes": "tips"}


@pytest.mark.parametrize("variant", ["default", "sharp-apex"])
def test_mesh_convergence_of_the_default(variant):
    """The dynamic preset (flat-topped ridges in surface contact, 4 ridges) and one uniform refinement.

    Measured (h, h/2; 2306 / 8962 DOFs): band power 242.72 / 262.57 (+8.2 %), normal force 0.204802 /
    0.201461 N (-1.63 %), friction 0.0400593 / 0.0391953 N (-2.16 %), strongest line 100.0 / 100.1 Hz.
    Bands: 4 % (normal force), 4.5 % (friction), 12 % (band power).

    What the force bands exclude is run alongside (``sharp-apex``): the same check with the sharp apexes
    in point contact, whose compliance grows as log(1/h), measured normal force -9.9 %, friction -8.5 %
    (2.5 x and 1.9 x outside the bands); it asserts that documented non-convergence within +-2.5 points,
    so the check keeps its power to tell the two apart. The band power does not separate them at this
    size (point contact: -6.7 %); its band only bounds it, and the full study at 20 ridges (slow)
    resolves it (-7.4 % against -14.7 %).
    """
    cfg = load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": 4,
                                                   **(SHARP if variant == "sharp-apex" else {})})
    a = _stats(run_dynamic(cfg, progress=False))
    b = _stats(run_dynamic(cfg.replace(**{"mesh.size": cfg.mesh.size / 2}), progress=False))
    _show(f"mesh h vs h/2 ({variant})", a, b)
    for x in (a, b):
        assert x["peak"] == pytest.approx(LINE, abs=x["df"])
    assert b["ndof"] > 3.5 * a["ndof"]
    assert b["power"] == pytest.approx(a["power"], rel=0.12)
    if variant == "default":
        for x in (a, b):
            assert 0.9 * 0.2 < x["ft"] / x["fn"] < 0.2
        assert b["fn"] == pytest.approx(a["fn"], rel=0.04)
        assert b["ft"] == pytest.approx(a["ft"], rel=0.045)
    else:
        assert b["fn"] / a["fn"] - 1 == pytest.approx(-0.099, abs=0.025)
        assert b["ft"] / a["ft"] - 1 == pytest.approx(-0.085, abs=0.025)


def _slip_intervals(events, n, travel):
    """Slip events per ridge over the steady second half of the travel."""
    m = events.travel >= travel / 2
    return np.bincount(events.ridge[m], minlength=n)


@pytest.mark.parametrize("solver", ["explicit", "modal"])
def test_slow_speed_limit_matches_the_quasistatic_coulomb_cascade(solver, monkeypatch, tmp_path):
    """v = 0.2 mm/s with heavy damping over 30 um (6 sharp ridges): the mean slip interval per ridge over
    the second half of the travel equals the quasi-static kinetic-Coulomb cascade's (an independent solver).

    This is the full study's configuration: it is cheap enough (about 17 s of CPU). Measured: 97 / 99
    slip events, mean interval 0.9278 / 0.9091 um (-2.0 %); the modal solver (20 kHz, dt 3.125 us):
    101 events, 0.8911 um (-4.0 %); band 8 %. (With no modes at all the modal solver is a quasi-static
    time stepping, and a node that has started to slip at mu_k keeps slipping under the steadily
    increasing load: the cascade's re-sticking after each event is a dynamic effect, so that limit is
    not the cascade.) What it excludes, measured with the
    same quasi-static reference: the dynamic run with mu_k = 0.25 instead of 0.2 gives -26.5 %, with
    mu_s = 0.35 instead of 0.4 -23.0 %. At 4 ridges the two solvers' cascades differ (-27 %, the edge
    ridges dominate), so the reduction stops at 6.
    """
    import quasistatic
    from quasistatic.metrics import slip_events

    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path))    # the modal solver's mode cache
    n, travel, v = 6, 30e-6, 2e-4
    common = {"geometry.n_ridges": n, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2}
    cq = load_config(preset="dynamic_sharp", overrides={**common, "friction.law": "coulomb", "quasistatic.method": "event",
                                                        "quasistatic.iterations": 400, "quasistatic.step": travel / 400})
    dq = quasistatic.run(cq)
    cd = load_config(preset="dynamic_sharp", overrides={
        **common, "scan.velocity": v, "dynamic.duration": 5e-3 + travel / v, "loading.ramp_time": 3e-3,
        "scan.ramp_time": 2e-3, "dynamic.damping_ratio": 0.3, "dynamic.damping_f1": 300.0, "dynamic.damping_f2": 1e5,
        "dynamic.solver": solver})
    ds = run_dynamic(cd, progress=False)
    cnt_d = _slip_intervals(slip_events(ds["contact_state"].values == SLIP, ds["surface_position"].values), n, travel)
    cnt_q = _slip_intervals(slip_events(dq["slipped"].values.astype(bool), dq["surface_travel"].values), n, travel)
    lam_q, lam_d = (travel / 2) / cnt_q.mean(), (travel / 2) / cnt_d.mean()
    print(f"\nslip events per ridge over the second half: quasi-static {cnt_q}, dynamic {cnt_d}; mean interval "
          f"{lam_q * 1e6:.4f} / {lam_d * 1e6:.4f} um ({lam_d / lam_q - 1:+.2%})")
    assert cnt_q.min() >= 5                          # a developed cascade on every ridge
    assert lam_d == pytest.approx(lam_q, rel=0.08)


@pytest.mark.parametrize("target, shift, tol", [
    # measured: 128 elements, +1.16 % mass: lowest mode 537.97 Hz -> -1.681 %
    pytest.param(0.8e-6, -0.0168, 0.002, id="0.8us"),
    # measured: 160 elements, +2.94 % mass: -4.101 % (the setting the full band study rejects)
    pytest.param(1.0e-6, -0.0410, 0.003, id="1us"),
])
def test_selective_mass_scaling_in_the_time_stepping(target, shift, tol):
    """The thesis mesh (4 ridges, refined sharp tips) with selective mass scaling, undamped, surface out of
    reach, started in the scaled system's lowest mode for 20 periods: the time stepping oscillates at that
    mode's discrete frequency and conserves the discrete energy, and the mode sits where the scaled mass
    puts it.

    This is the reduced form of the band study (``test_dynamics_slow``): what mass scaling does to the
    band of interest is what it does to the low modes. The band study itself cannot be cut down: at 4 or
    10 ridges and 40 ms the thesis-mesh grating runs slide in full slip, quasi-statically at the line,
    and their 60-500 Hz band power moved by less than 0.03 % even at the 1 us target (measured), so a
    reduced spectrum check could not fail. Here a solver that stepped with the unscaled mass would be
    1.7 % / 4.1 % off the asserted frequency (band 1e-7; measured -6.5e-9 / +1.8e-8), and a different
    added mass moves the mode out of its band: 1.16 % -> 2.94 % added mass moves it 2.4 points, 12 x the
    +-0.2 point band. Energy drift: measured 6.9e-13 / 7.9e-13, band 1e-10.
    """
    from ridgedyn.fem.assembly import natural_frequencies
    from ridgedyn.fem.model import build_model

    cfg = load_config(preset="thesis", overrides={"geometry.n_ridges": 4, "dynamic.damping_ratio": 0.0,
                                                  "dynamic.solver": "explicit", "dynamic.mass_scaling_dt": target, "dynamic.sample_rate": 40000.0,
                                                  "dynamic.chunk_samples": 2000, "dynamic.duration": 1e-3})
    model = build_model(cfg)
    fe, free = model.fe, model.free
    m = build_setup(cfg, model).mass_scaling.m
    f_unscaled = float(natural_frequencies(fe.K, fe.M_lumped, free, 1)[0])
    f_scaled, modes = natural_frequencies(fe.K, m, free, 1, return_modes=True)
    f_scaled = float(f_scaled[0])
    cfg = cfg.replace(**{"dynamic.duration": 20 / f_scaled})
    su = build_setup(cfg, model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)     # surface far above: free vibration
    np.testing.assert_allclose(np.asarray(su.system.m), m, rtol=1e-12)
    u0 = modes[:, 0] * 1e-6 / np.abs(modes[:, 0]).max()
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(u0=u0), progress=False)
    E = ds["kinetic"].values + ds["strain"].values
    k = ds["kinetic"].values - ds["kinetic"].values.mean()
    t = ds["time"].values
    i = np.nonzero((k[:-1] < 0) & (k[1:] >= 0))[0]
    tc = t[i] - k[i] * (t[i + 1] - t[i]) / (k[i + 1] - k[i])
    f_meas = 0.5 / np.polyfit(np.arange(tc.size), tc, 1)[0]
    f_discrete = 2 / su.dt * np.arcsin(np.pi * f_scaled * su.dt) / (2 * np.pi)
    drift = np.abs(E - E[0]).max() / E[0]
    print(f"\nmass scaling to {target:g} s: dt {su.dt:.4g} s, lowest mode {f_unscaled:.3f} -> {f_scaled:.3f} Hz "
          f"({f_scaled / f_unscaled - 1:+.3%}); stepped at {f_meas:.6f} Hz ({f_meas / f_discrete - 1:+.2e} off the "
          f"discrete frequency); energy drift {drift:.2e}")
    assert su.dt > 3.5 * 0.18e-6                        # the point of it: 0.18 us unscaled (damped) step
    assert f_meas == pytest.approx(f_discrete, rel=1e-7)
    assert drift < 1e-10
    assert f_scaled / f_unscaled - 1 == pytest.approx(shift, abs=tol)
