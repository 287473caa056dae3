"""Dynamic solver verification (issue 4): operator, time step, free vibration, energy, stick, penetration, grating."""
import jax
import numpy as np
import pytest

from ridgedyn.config import INCH, ConfigError, load_config
from ridgedyn.physics.contact import STICK
from ridgedyn.solvers.run import (NumericalBlowUp, build_setup, element_operator, run_dynamic, summarize)
from ridgedyn.fem.assembly import natural_frequencies
from ridgedyn.fem.model import build_model

SMALL = {"geometry.n_ridges": 4, "dynamic.solver": "explicit"}  # this file verifies the explicit solver


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={**SMALL, **kw})


@pytest.fixture(scope="module")
def small_model():
    return build_model(_cfg())


@pytest.mark.parametrize("preset", ["dynamic", "thesis"])
def test_element_operator_equals_assembled_K(preset):
    m = build_model(load_config(preset=preset, overrides=SMALL))
    op = element_operator(m.fe)
    x = np.random.default_rng(0).standard_normal(m.fe.ndof)
    ref = m.fe.K @ x
    np.testing.assert_allclose(np.asarray(op(jax.numpy.asarray(x))), ref, atol=1e-9 * np.abs(ref).max())


def test_user_dt_above_stable_limit_is_refused(small_model):
    su = build_setup(_cfg(), small_model)
    with pytest.raises(ConfigError, match=r"dynamic\.dt must be in \[0, "):
        build_setup(_cfg(**{"dynamic.dt": 1.01 * su.dt_stable}), small_model)
    ok = build_setup(_cfg(**{"dynamic.dt": 0.99 * su.dt_stable}), small_model)
    assert ok.dt <= 0.99 * su.dt_stable and (1 / 20000.0) / ok.dt == pytest.approx(ok.n_sub)


def test_stable_limit_is_sharp_and_blowup_is_caught(small_model):
    """Undamped: 0.98 x the computed limit runs; 1.03 x blows up, is detected and reported."""
    cfg = _cfg(**{"dynamic.damping_ratio": 0.0, "dynamic.duration": 4e-3, "dynamic.chunk_samples": 20})
    su = build_setup(cfg, small_model)
    dt_lim = 2.0 / su.omega_max
    assert su.dt_stable == pytest.approx(dt_lim)
    good = su.with_system(dt=0.98 * dt_lim)
    ds = run_dynamic(cfg, setup=good, progress=False)
    assert np.isfinite(ds["kinetic"].values).all()
    bad = su.with_system(dt=1.03 * dt_lim)
    with pytest.raises(NumericalBlowUp, match="time step") as exc:
        run_dynamic(cfg, setup=bad, progress=False)
    part = exc.value.dataset
    assert part.attrs["complete"] == 0 and np.isfinite(part["kinetic"].values).all()


def test_free_vibration_energy_and_frequency():
    """Undamped, frictionless, surface out of reach: lowest lumped mode, 100 periods (2-ridge section).

    Central difference conserves the discrete invariant ``E* = 1/2 v.M v - dt^2/8 v.K v + 1/2 u_bar.K u_bar``
    exactly, and oscillates at the discrete frequency ``sin(w_d dt / 2) = w dt / 2``. Measured (x86-64,
    float64; f1 = 342.1 Hz, w dt = 4.5e-3, 14 k steps): energy drift 5.0e-11 of E*, fitted frequency
    -2.8e-10 off the discrete one. Bands: 10x and 36x those. What they exclude, measured on the same run:
    the energy without the -dt^2/8 term drifts 5.0e-6 (10^4 x the band), and the continuous frequency f1
    is 8.4e-7 away from the discrete one (84 x the band), so a wrong energy or a wrong step shows.
    """
    small_model = build_model(_cfg(**{"geometry.n_ridges": 2}))
    f_ref, modes = natural_frequencies(small_model.fe.K, small_model.fe.M_lumped, small_model.free, 1,
                                       return_modes=True)
    f1 = float(f_ref[0])
    periods = 100
    cfg = _cfg(**{"geometry.n_ridges": 2, "dynamic.damping_ratio": 0.0, "dynamic.duration": periods / f1,
                  "dynamic.sample_rate": 40000.0, "dynamic.chunk_samples": 2000, "output.field_rate": 1000.0})
    su = build_setup(cfg, small_model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)   # surface far above
    u0 = modes[:, 0] * 1e-6 / np.abs(modes[:, 0]).max()
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(u0=u0), progress=False)
    assert (ds["contact_state"].values == 0).all()
    E = ds["kinetic"].values + ds["strain"].values
    assert np.abs(E - E[0]).max() / E[0] < 5e-10
    # the same energy without the -dt^2/8 v.K v term (v = v_{n-1/2} of the stored fields) is not conserved
    v = ds["field_v"].values
    vkv = np.einsum("ti,ti->t", v, np.asarray((small_model.fe.K @ v.T).T))
    naive = E[::su.field_every] + su.dt ** 2 / 8 * vkv
    assert np.abs(naive - naive[0]).max() / naive[0] > 1e-6
    # kinetic energy ~ sin^2(w t): rising zero crossings of (KE - mean) every half period; fitted period
    k = ds["kinetic"].values - ds["kinetic"].values.mean()
    t = ds["time"].values
    i = np.nonzero((k[:-1] < 0) & (k[1:] >= 0))[0]
    tc = t[i] - k[i] * (t[i + 1] - t[i]) / (k[i + 1] - k[i])
    f_meas = 0.5 / np.polyfit(np.arange(tc.size), tc, 1)[0]
    w = 2 * np.pi * f1
    f_discrete = 2 / su.dt * np.arcsin(w * su.dt / 2) / (2 * np.pi)
    assert f_meas == pytest.approx(f_discrete, rel=1e-8)
    assert abs(f_discrete / f1 - 1) > 50 * 1e-8      # the band resolves the integrator's dispersion


@pytest.fixture(scope="module")
def stick_slip(small_model):
    cfg = _cfg(**{"friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.02,
                  "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3})
    su = build_setup(cfg, small_model)
    return cfg, su, run_dynamic(cfg, setup=su, progress=False)


def test_energy_balance_and_dissipation_sign(stick_slip):
    cfg, su, ds = stick_slip
    s = summarize(ds)
    assert s["slip_events"] > 0 and 0 < s["stick_fraction"] < 1           # a genuine stick-slip run
    assert s["energy_balance_error"] < 0.01 and s["max_energy_balance_error"] < 0.01
    assert s["friction_dissipated"] > 0
    # the balance closes to round-off once the kinematic contact's impact loss is booked (the discrete
    # energy identity of central difference, checked independently: E + D_damp = W_body + E0) ...
    e0 = float(ds.attrs["initial_energy"])
    ident = ds["kinetic"] + ds["strain"] + ds["damping_dissipated"] - ds["body_work"] - e0
    assert float(np.abs(ident).max()) < 1e-9 * s["friction_dissipated"]
    # ... and that contact-constraint work is a small share of the dissipation
    assert abs(s["impact_fraction"]) < 0.05
    inc = np.diff(ds["friction_dissipated"].values)
    assert inc.min() >= -1e-12 * s["friction_dissipated"]
    assert s["max_penetration"] == 0.0
    # pressure proxy = base reaction / (base length x depth); in quasi-static balance with the contact load
    late = ds["time"].values > 0.015
    np.testing.assert_allclose(ds["pressure"].values[late].mean() * su.core_area,
                               ds["normal_force"].values[late].mean(), rtol=0.02)


def test_sticking_node_moves_with_surface_to_machine_precision(stick_slip):
    cfg, su, ds = stick_slip
    sysm = su.system
    step = jax.jit(lambda s: sysm.step(s))
    st = sysm.initial_state()
    t = ds["time"].values
    cand = np.nonzero((t > 4.5e-3) & (ds["contact_state"].values == STICK).any(axis=1))[0]
    assert cand.size, "no sticking node while sliding"
    n_pre = max(int(cand[0]) * su.n_sub - 60, 0)       # 60 steps before a sampled stick, while sliding
    run = jax.jit(lambda s: jax.lax.fori_loop(0, n_pre, lambda i, q: sysm.step(q), s))
    st = run(st)                                    # into the sliding phase
    n_stick = 0
    for _ in range(120):
        new = step(st)
        x0 = np.asarray(sysm.X0 + st.u[sysm.cx])
        x1 = np.asarray(sysm.X0 + new.u[sysm.cx])
        y1 = np.asarray(sysm.Y0 + new.u[sysm.cy])
        t0, t1 = float(st.n) * sysm.dt, float(new.n) * sysm.dt
        ds_ = float(sysm.scan.position(t1)) - float(sysm.scan.position(t0))
        stick = np.asarray(new.cstate) == STICK
        n_stick += stick.sum()
        # bit-exact in the step; one rounding when stored as a displacement u = x - X0
        assert np.all(np.abs(x1[stick] - (x0[stick] + ds_)) <= 4 * np.finfo(float).eps * np.abs(x1[stick]))
        ys = float(sysm.level(t1)) - np.asarray(sysm.surface.height(x1 - float(sysm.scan.position(t1))))
        assert np.all(y1 <= ys)
        st = new
    assert n_stick > 0


def test_force_mode_carries_the_prescribed_load(small_model):
    cfg = _cfg(**{"loading.mode": "force", "loading.normal_force": 0.1, "dynamic.duration": 0.015,
                  "loading.ramp_time": 3e-3})
    ds = run_dynamic(cfg, model=small_model, progress=False)
    late = ds["time"].values > 0.01
    assert ds["normal_force"].values[late].mean() == pytest.approx(0.1, rel=0.02)
    assert ds["pressure"].values[late].mean() * ds.attrs["core_area"] == pytest.approx(0.1, rel=0.02)
    assert ds["core_position"].values[-1] > 0      # the core moved up into the surface
    s = summarize(ds)
    assert s["energy_balance_error"] < 0.01


def test_diffrax_driver_matches_scan_driver(small_model):
    over = {"dynamic.duration": 2e-3, "friction.mu_static": 0.4, "dynamic.sampling": "instant"}
    a = run_dynamic(_cfg(**over), model=small_model, progress=False)
    b = run_dynamic(_cfg(**over, **{"dynamic.driver": "diffrax"}), model=small_model, progress=False)
    for v in ("pressure", "contact_fn", "kinetic", "friction_dissipated"):
        np.testing.assert_allclose(b[v].values, a[v].values, rtol=1e-12, atol=1e-30)


def _dominant_frequency(t, p, fmin, fmax):
    p = p - np.polyval(np.polyfit(t, p, 1), t)
    f = np.linspace(fmin, fmax, 4000)
    amp = np.abs(np.exp(-2j * np.pi * f[:, None] * t[None, :]) @ (p * np.hanning(t.size)))
    return f[np.argmax(amp)]


@pytest.mark.parametrize("ridges", [{}, {"geometry.ridge_profile": "triangle", "contact.nodes": "tips"}],
                         ids=["flat-topped", "sharp-apex"])
def test_sine_grating_line_at_v_over_wavelength(ridges):
    # a grating at the ridge period: every ridge sees the same phase, each flat summit half a wavelength
    # (a wavelength near the summit width would cancel the line over each summit)
    lam = INCH / 64
    out = []
    for v in (0.04, 0.08):
        cfg = _cfg(**{"surface.kind": "sine", "surface.amplitude": 1e-6, "surface.wavelength": lam,
                      "scan.velocity": v, "dynamic.duration": 0.04, "loading.ramp_time": 2e-3,
                      "scan.ramp_time": 1e-3, **ridges})
        ds = run_dynamic(cfg, progress=False)
        t = ds["time"].values
        w = t > 4e-3
        out.append(_dominant_frequency(t[w], ds["pressure"].values[w], 30.0, 1000.0))
    assert out[0] == pytest.approx(0.04 / lam, rel=0.05)
    assert out[1] == pytest.approx(2 * out[0], rel=0.05)


def test_flat_skin_needs_surface_contact():
    with pytest.raises(ConfigError, match="contact.nodes"):
        build_setup(_cfg(**{"geometry.ridge_profile": "flat", "contact.nodes": "tips"}))
    cfg = _cfg(**{"geometry.ridge_profile": "flat", "contact.nodes": "surface", "dynamic.duration": 3e-3,
                  "loading.ramp_time": 2e-3})
    ds = run_dynamic(cfg, progress=False)
    assert ds.sizes["contact"] > 4 and ds["normal_force"].values[-1] > 0
    assert summarize(ds)["max_penetration"] == 0.0


def test_fields_and_sensors_have_the_documented_shapes(small_model):
    cfg = _cfg(**{"dynamic.duration": 1e-3, "output.field_rate": 5000.0})
    ds = run_dynamic(cfg, model=small_model, progress=False)
    assert ds["field_u"].dims == ("field_time", "dof") and ds.sizes["field_time"] == 5
    assert ds.sizes["dof"] == small_model.fe.ndof
    assert ds["probe_sxx"].dims == ("time", "probe") and ds.sizes["probe"] == 4
    for k in ("pressure", "friction_force", "normal_force", "contact_fn", "contact_ft", "contact_state",
              "surface_position", "kinetic", "strain", "damping_dissipated", "friction_dissipated",
              "external_work", "base_sensor_pressure"):
        assert k in ds
    with pytest.raises(ConfigError, match="output.field_rate"):
        build_setup(_cfg(**{"output.field_rate": 3000.0}), small_model)


@pytest.mark.parametrize("overrides, nodes_per_wavelength", [
    ({"surface.wavelength": 100e-6}, 100 / (INCH / 512 * 1e6)),                    # flat summits, too coarse
    ({"surface.wavelength": 0.8e-3}, 800 / (INCH / 512 * 1e6)),                    # resolved: no warning
    ({"surface.kind": "random", "surface.lambda_min": 50e-6}, 50 / (INCH / 512 * 1e6)),
    ({"surface.wavelength": 100e-6, "geometry.ridge_profile": "triangle", "contact.nodes": "tips"}, None),  # points
])
def test_surface_sampling_is_checked_against_the_summit_node_spacing(overrides, nodes_per_wavelength):
    import warnings

    from ridgedyn.solvers.explicit.setup import MIN_NODES_PER_WAVELENGTH, SurfaceSamplingWarning, check_surface_sampling, contact_dofs

    cfg = _cfg(**{"surface.kind": "sine", **overrides})
    model = build_model(cfg)
    cd = contact_dofs(model, cfg.contact.nodes)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        n = check_surface_sampling(cfg, model, cd)
    warned = [w for w in caught if issubclass(w.category, SurfaceSamplingWarning)]
    if nodes_per_wavelength is None:
        assert n is None and not warned
        return
    assert n == pytest.approx(nodes_per_wavelength, rel=1e-9)  # P2 summit nodes every mesh.size / 2
    assert bool(warned) == (n < MIN_NODES_PER_WAVELENGTH)
    if warned:
        assert "surface.wavelength" in str(warned[0].message) and "mesh.size" in str(warned[0].message)


def test_initial_overlap_with_the_bumps_is_removed_in_the_first_step():
    """At t = 0 the undeformed flat summits overlap the random surface's bumps; after the first step no node
    is inside the surface (the kinematic corrector puts every touching node exactly on it)."""
    cfg = _cfg(**{"surface.kind": "random", "dynamic.duration": 2e-3, "loading.ramp_time": 1e-3})
    ds = run_dynamic(cfg, progress=False)
    s = summarize(ds)
    assert s["initial_overlap"] > 0.1 * cfg.surface.rms
    assert s["max_penetration"] == 0.0


@pytest.mark.parametrize("overrides", [{}, {"geometry.ridge_profile": "flat"}, {"contact.nodes": "tips",
                                        "geometry.ridge_profile": "triangle"}])
def test_contact_areas_tile_the_section(overrides):
    from ridgedyn.solvers.explicit.setup import contact_areas, contact_dofs

    for level in (0, 1):
        cfg = _cfg(**overrides)
        cfg = cfg.replace(**{"mesh.size": cfg.mesh.size / 2 ** level})
        m = build_model(cfg)
        cd = contact_dofs(m, cfg.contact.nodes)
        a = contact_areas(m, cd, cfg.contact.nodes)
        assert a.shape == (cd.shape[0],) and (a > 0).all()
        assert a.sum() == pytest.approx(m.geometry.width * m.fe.depth, rel=1e-12)


def test_sublinear_friction_is_a_law_in_pressure_so_refinement_keeps_the_total():
    """Smooth skin sliding on a flat surface (mu_s = mu_k: steady full slip) under the sub-linear law
    (m = 0.6): the total friction is the same on the default and a refined mesh, although each node of
    the refined mesh carries about half the force. By Jensen's inequality (x^m concave) it cannot exceed
    the uniform-pressure value mu p0 A (Fn / (p0 A))^m. A law in nodal force with a fixed F0 would change
    the total by about 2^(1 - m) under refinement (measured +31 % on the same nodal forces)."""
    from ridgedyn.physics.contact import SLIP

    m_exp, mu = 0.6, 0.3
    base = {"geometry.ridge_profile": "flat", "friction.mu_static": mu, "friction.mu_kinetic": mu,
            "friction.pressure_exponent": m_exp, "dynamic.duration": 0.012, "loading.ramp_time": 2e-3,
            "scan.ramp_time": 2e-3, "scan.velocity": 0.02}
    res = []
    for level in (0, 1):
        cfg = _cfg(**base)
        cfg = cfg.replace(**{"mesh.size": cfg.mesh.size / 2 ** level})
        su = build_setup(cfg)
        ds = run_dynamic(cfg, setup=su, progress=False)
        w = ds["time"].values > 8e-3
        fn, ft = ds["normal_force"].values[w], ds["friction_force"].values[w]
        area = su.model.geometry.width * su.model.fe.depth
        p0 = cfg.friction.reference_pressure
        uniform = mu * p0 * area * (fn / (p0 * area)) ** m_exp
        assert (np.abs(ft) <= uniform * (1 + 1e-9)).all()
        assert (ds["contact_state"].values[w] == SLIP).mean() > 0.9
        res.append((fn.mean(), np.abs(ft).mean(), su.contact_dofs.shape[0]))
    (fn0, ft0, n0), (fn1, ft1, n1) = res
    assert n1 > 1.9 * n0
    assert fn1 == pytest.approx(fn0, rel=0.005)
    assert ft1 == pytest.approx(ft0, rel=0.01)


@pytest.mark.parametrize("driver", ["scan", "diffrax"])
def test_blowup_stops_at_the_step_in_both_drivers(small_model, driver):
    """Above the stable limit: the chunk runner's final state is the step that flagged the blow-up, not the end
    of its sample or of the chunk."""
    from ridgedyn.solvers.run import make_runner

    cfg = _cfg(**{"dynamic.damping_ratio": 0.0, "dynamic.duration": 4e-3, "dynamic.chunk_samples": 80,
                  "dynamic.driver": driver, "dynamic.sampling": "instant" if driver == "diffrax" else "mean"})
    su = build_setup(cfg, small_model)
    bad = su.with_system(dt=1.03 * 2.0 / su.omega_max)
    runner, S = make_runner(bad, progress=False)
    final, _ = runner(bad.system.initial_state())
    n_bad = int(final.bad_step)
    assert 0 < n_bad < S * su.n_sub
    assert n_bad % su.n_sub != 0                       # a step inside a sample ...
    assert int(final.n) == n_bad                        # ... and the state stopped there
