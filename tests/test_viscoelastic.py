"""Viscoelastic (Prony series) skin: relaxation, hysteresis, energy balance, calibration, elastic unchanged."""
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.config import ConfigError, load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics.viscoelastic import (PAWLUK_HOWE_TAU, PronySeries, calibrate_magnitudes, from_material,
                                           operator)
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize

SMALL = {"geometry.n_ridges": 2, "material.model": "prony", "dynamic.solver": "explicit"}  # the modal one: test_modal*.py


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={**SMALL, **kw})


@pytest.fixture(scope="module")
def frozen():
    """A viscoelastic setup whose masses are infinite (u advances at its initial velocity), surface out of reach."""
    cfg = _cfg(**{"dynamic.damping_ratio": 0.0, "dynamic.sample_rate": 2000.0})
    su = build_setup(cfg)
    sysm = eqx.tree_at(lambda s: s.minv, su.system, jnp.zeros_like(su.system.minv))
    sysm = eqx.tree_at(lambda s: s.apex_y, sysm, su.system.apex_y + 1.0)
    return su, sysm


def _run(sysm, st, n_steps, every):
    step = jax.jit(lambda s: jax.lax.fori_loop(0, every, lambda i, q: sysm.step(q), s))
    out = []
    for _ in range(n_steps // every):
        out.append((float(st.n) * float(sysm.dt), np.asarray(sysm.reaction(st))))
        st = step(st)
    return out


def test_step_strain_relaxes_as_the_prony_series(frozen):
    """Step displacement held fixed: the internal force is K u0 g(t) at every sample (exact recursion)."""
    su, sysm = frozen
    model = su.model
    rng = np.random.default_rng(1)
    u0 = np.zeros(model.fe.ndof)
    u0[su.free] = 1e-6 * rng.standard_normal(su.free.size)
    st = sysm.initial_state(u0=u0)
    Ku0 = model.fe.K @ u0
    series = su.prony
    n_sub = int(round(20e-3 / su.dt / 40))
    worst = 0.0
    for t, r in _run(sysm, st, 40 * n_sub, n_sub):
        ref = Ku0 * series.relaxation(t)
        worst = max(worst, np.abs(r - ref).max() / np.abs(Ku0).max())
    assert worst < 1e-11
    # the relaxed fraction is the documented g_inf = 1 - sum g
    assert series.relaxation(1e4) == pytest.approx(series.g_inf, rel=1e-12)


def test_constant_rate_ramp_matches_the_analytic_ramp_response(frozen):
    """``u = v0 t``: ``f(t) = K v0 [g_inf t + sum g_i tau_i (1 - exp(-t / tau_i))]`` (piecewise-linear input: exact)."""
    su, sysm = frozen
    rng = np.random.default_rng(2)
    v0 = np.zeros(su.model.fe.ndof)
    v0[su.free] = 1e-4 * rng.standard_normal(su.free.size)
    st = sysm.initial_state(v0=v0)
    Kv0 = su.model.fe.K @ v0
    g, tau, ginf = su.prony.g, su.prony.tau, su.prony.g_inf
    n_sub = int(round(10e-3 / su.dt / 20))
    worst = 0.0
    for t, r in _run(sysm, st, 20 * n_sub, n_sub):
        ref = Kv0 * (ginf * t + np.sum(g * tau * -np.expm1(-t / tau)))
        worst = max(worst, np.abs(r - ref).max() / max(np.abs(Kv0).max() * t, 1e-300))
    assert worst < 1e-9


@pytest.mark.parametrize("freq", [30.0, 250.0, 2000.0])
def test_loss_per_cycle_is_the_analytic_loss_modulus(freq):
    """Sinusoidal strain (one DOF, K = 1): the loop area and the solver's closed-form dissipation both equal pi E'' eps0^2."""
    series = PronySeries(np.array([0.665, 0.192, 0.109]), np.array(PAWLUK_HOWE_TAU))
    op = operator(series)
    T = 1.0 / freq
    n_per = 4000
    dt = T / n_per
    a, b, c_hh, c_hd, c_dd = (np.asarray(x) for x in op.coefficients(dt))
    n_cycles = 3
    n = n_cycles * n_per
    t = dt * np.arange(n + 1)
    eps = np.sin(2 * np.pi * freq * t)
    # start on the steady-state cycle of every arm: h_i(0) from the complex modulus
    wt = 2 * np.pi * freq * series.tau
    h = series.g * wt / (1 + wt * wt)            # Im-part of g_i i w tau / (1 + i w tau) times cos(0) = 1
    sig = np.empty(n + 1)
    diss = np.zeros(n + 1)
    sig[0] = series.g_inf * eps[0] + h.sum()
    for k in range(n):
        d = eps[k + 1] - eps[k]
        diss[k + 1] = diss[k] + np.sum(c_hh * h * h + c_hd * h * d + c_dd * d * d)
        h = a * h + b * d
        sig[k + 1] = series.g_inf * eps[k + 1] + h.sum()
    last = slice(n - n_per, n + 1)
    loop = np.sum(0.5 * (sig[last][1:] + sig[last][:-1]) * np.diff(eps[last]))
    ref = np.pi * series.complex_modulus(2 * np.pi * freq)[1]
    assert loop == pytest.approx(ref, rel=1e-5)
    assert diss[n] - diss[n - n_per] == pytest.approx(ref, rel=1e-5)


STICK_SLIP = {"geometry.n_ridges": 4, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.01,
              "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3}


@pytest.fixture(scope="module")
def stick_slip_prony():
    cfg = _cfg(**STICK_SLIP)
    return cfg, run_dynamic(cfg, progress=False)


def test_energy_balance_books_the_viscous_dissipation(stick_slip_prony):
    cfg, ds = stick_slip_prony
    s = summarize(ds)
    assert s["slip_events"] > 0
    assert s["viscous_dissipated"] > 0
    # the discrete identity holds to round-off ...
    assert s["energy_identity_error"] < 1e-9
    # ... and the balance, whose viscous term is integrated independently, closes to what was measured
    # (1.2e-5 of the dissipation) while the viscous dissipation is a share of it the check would see
    assert s["max_energy_balance_error"] < 3e-5
    diss = ds["damping_dissipated"].values[-1] + ds["viscous_dissipated"].values[-1] \
        + ds["friction_dissipated"].values[-1] + ds["impact_dissipated"].values[-1]
    assert ds["viscous_dissipated"].values[-1] / diss > 1000 * s["max_energy_balance_error"]
    assert np.all(np.diff(ds["viscous_dissipated"].values) >= 0)


def test_viscous_energy_balance_converges_at_second_order(stick_slip_prony):
    """The balance's gap (closed-form arm dissipation against the centred work on the arms) is O(dt^2):
    measured 1.21e-5, 2.86e-6, 6.85e-7 at dt, dt/2, dt/4."""
    cfg, ds = stick_slip_prony
    fine = run_dynamic(cfg.replace(**{"dynamic.dt": 0.5 * ds.attrs["dt"]}), progress=False)
    ratio = summarize(ds)["max_energy_balance_error"] / summarize(fine)["max_energy_balance_error"]
    assert 3.6 < ratio < 4.6


def test_calibration_reproduces_the_defaults_and_the_measured_loss():
    cal = calibrate_magnitudes()
    series = from_material(_cfg().material)
    np.testing.assert_allclose(series.g, cal.g, atol=5e-4)
    np.testing.assert_allclose(series.tau, PAWLUK_HOWE_TAU)
    for t_load in (0.01, 0.03, 0.1, 0.3, 1.0):
        assert 0.77 <= series.triangle_cycle_loss(t_load) <= 0.83


@pytest.mark.parametrize("over", [{"material.prony_g1": 0.8, "material.prony_g2": 0.2},
                                  {"material.prony_g1": 0.0, "material.prony_g2": 0.0, "material.prony_g3": 0.0}])
def test_prony_magnitudes_outside_the_range_are_refused(over):
    with pytest.raises(ConfigError, match=r"^material\.prony_g1 must be in \[0, "):
        _cfg(**over)
    with pytest.raises(ConfigError, match=r"material\.prony_tau2 must be in \(0, "):
        _cfg(**{"material.prony_tau2": 0.0})


GOLDEN = Path(__file__).parent / "data" / "elastic_explicit_golden.npz"
CASES = {
    "disp": {"geometry.n_ridges": 4, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 3e-3,
             "loading.ramp_time": 1e-3, "scan.ramp_time": 5e-4, "surface.kind": "sine", "surface.wavelength": 4e-4},
    "force": {"geometry.n_ridges": 4, "loading.mode": "force", "loading.normal_force": 0.1, "dynamic.duration": 3e-3,
              "loading.ramp_time": 1e-3, "dynamic.damping_ratio": 0.1},
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_elastic_model_reproduces_the_solver_before_viscoelasticity(case, monkeypatch):
    """Regression detector: ``material.model = 'elastic'`` gives the outputs of the solver before the Prony and
    fluid-core terms existed (reference written by that version, of values at the sample times; bit-identical on
    the machine that wrote it, compared to 1e-12 so that another BLAS/XLA build still passes).

    That version interpolated the surface's table linearly; the profile is now C1 (:mod:`ridgedyn.physics.surfaces`),
    which moves the sine case's pressure by 3e-6 relative, the linear table's own error. The run therefore takes the
    linear interpolation back, and the compiled programs are dropped before and after it so that none built with
    the other profile is reused."""
    import jax

    from ridgedyn.physics.surfaces import Surface, linear_height

    ref = np.load(GOLDEN)
    jax.clear_caches()
    monkeypatch.setattr(Surface, "height", linear_height)
    try:
        ds = run_dynamic(load_config(preset="dynamic", overrides={**CASES[case], "dynamic.solver": "explicit",
                                                                  "dynamic.sampling": "instant"}), progress=False)
    finally:
        monkeypatch.undo()
        jax.clear_caches()
    renamed = {"base_patch_pressure": "base_sensor_pressure"}
    for key in ref.files:
        name, var = key.split("/")
        var = {"base_patch_pressure": "base_sensor_pressure"}.get(var, var)  # renamed since the reference was written
        if name != case:
            continue
        var = renamed.get(var, var)
        scale = max(np.abs(ref[key]).max(), 1e-300)
        np.testing.assert_allclose(ds[var].values, ref[key], rtol=0, atol=1e-12 * scale, err_msg=var)


@pytest.mark.parametrize("over, key", [({"material.model": "prony"}, "material.model"),
                                       ({"core.model": "fluid"}, "core.model")])
def test_quasistatic_cascade_refuses_the_dynamic_models(over, key):
    from quasistatic.results import simulate

    with pytest.raises(ConfigError, match=rf"^{key} must be "):
        simulate(load_config(overrides={"geometry.n_ridges": 2, **over}))


def test_modal_prony_maps_balance_energy_exactly():
    from ridgedyn.physics.viscoelastic import ModalPronyMaps, modal_prony_maps

    series = from_material(_cfg().material)
    omega = 2 * np.pi * np.array([80.0, 700.0, 5000.0])
    h = 1e-4
    maps = modal_prony_maps(series, omega, c=np.array([0.0, 30.0, 300.0]), h=h)
    rng = np.random.default_rng(3)
    q, v = rng.standard_normal(3), 1e3 * rng.standard_normal(3)
    hv = rng.standard_normal((3, 3))
    g0, g1 = 1e5 * rng.standard_normal(3), 1e5 * rng.standard_normal(3)
    x0 = np.concatenate([q[:, None], v[:, None], hv], axis=1)
    x1 = np.einsum("kij,kj->ki", maps.A, x0) + maps.B0 * g0[:, None] + maps.B1 * g1[:, None]
    z0 = np.concatenate([x0, g0[:, None], ((g1 - g0) / h)[:, None]], axis=1)
    quad = lambda Q: np.einsum("ki,kij,kj->k", z0, Q, z0)  # noqa: E731
    E0 = ModalPronyMaps.stored_energy(series, omega, x0[:, 0], x0[:, 1], x0[:, 2:])
    E1 = ModalPronyMaps.stored_energy(series, omega, x1[:, 0], x1[:, 1], x1[:, 2:])
    np.testing.assert_allclose(E1 - E0 + quad(maps.Qd) + quad(maps.Qv), quad(maps.Qw), rtol=1e-9,
                               atol=1e-12 * np.abs(E0).max())
    assert np.all(quad(maps.Qv) > 0)


ERR_MODAL = 2e-5   # measured 8.7e-6 (second order: 2.2e-6 at dt / 2)


def test_explicit_solver_follows_the_exact_modal_prony_solution():
    """Lowest mode started from rest-relaxed arms (h = g u0): the explicit run's modal coordinate follows the
    exact (matrix-exponential) modal solution of the Prony skin; an independent check of the per-DOF recursion."""
    from ridgedyn.fem.assembly import natural_frequencies
    from ridgedyn.physics.viscoelastic import modal_prony_maps

    cfg = _cfg(**{"dynamic.damping_ratio": 0.0, "dynamic.sample_rate": 20000.0, "dynamic.duration": 0.02,
                  "output.field_rate": 20000.0, "dynamic.chunk_samples": 400})
    model = build_model(cfg)
    f, modes = natural_frequencies(model.fe.K, model.fe.M_lumped, model.free, 1, return_modes=True)
    su = build_setup(cfg, model).with_system(apex_y=build_setup(cfg, model).system.apex_y + 1.0)
    phi = modes[:, 0]
    u0 = phi * 1e-6 / np.abs(phi).max()
    # at rest at t = 0: the half-step velocity v_{-1/2} = -dt/2 a_0 (else an O(omega dt) start-up error)
    v0 = np.zeros_like(u0)
    v0[su.free] = 0.5 * su.dt * (model.fe.K @ u0)[su.free] / np.asarray(su.system.m)[su.free]
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(u0=u0, v0=v0), progress=False)
    q_fe = ds["field_u"].values @ (model.fe.M_lumped * phi)
    q0 = float(u0 @ (model.fe.M_lumped * phi))
    T = 1.0 / cfg.dynamic.sample_rate
    maps = modal_prony_maps(su.prony, 2 * np.pi * f, c=0.0, h=T)
    x = np.concatenate([[q0, 0.0], su.prony.g * q0])
    q_ex = []
    for _ in range(q_fe.size):
        q_ex.append(x[0])
        x = maps.A[0] @ x
    q_ex = np.array(q_ex)
    err = np.abs(q_fe - q_ex).max() / abs(q0)
    assert err < ERR_MODAL
    assert np.abs(q_ex[-200:]).max() < 0.9 * abs(q0)       # the arms did relax and damp the mode
