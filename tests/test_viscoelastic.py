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

SMALL = {"geometry.n_ridges": 2, "material.model": "prony"}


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


@pytest.fixture(scope="module")
def stick_slip_prony():
    cfg = _cfg(**{"geometry.n_ridges": 4, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2,
                  "dynamic.duration": 0.01, "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3})
    return cfg, run_dynamic(cfg, progress=False)


def test_energy_balance_books_the_viscous_dissipation(stick_slip_prony):
    cfg, ds = stick_slip_prony
    s = summarize(ds)
    assert s["slip_events"] > 0
    assert s["viscous_dissipated"] > 0
    # the discrete identity holds to round-off ...
    assert s["energy_identity_error"] < 1e-9
    # ... and the balance, whose viscous term is integrated independently, closes to what was measured
    # (1.6e-4 of the dissipation) while the viscous dissipation is a share of it the check would see
    assert s["max_energy_balance_error"] < 1e-3
    diss = ds["damping_dissipated"].values[-1] + ds["viscous_dissipated"].values[-1] \
        + ds["friction_dissipated"].values[-1] + ds["impact_dissipated"].values[-1]
    assert ds["viscous_dissipated"].values[-1] / diss > 20 * s["max_energy_balance_error"]
    assert np.all(np.diff(ds["viscous_dissipated"].values) >= 0)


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
def test_elastic_model_reproduces_the_solver_before_viscoelasticity(case):
    """Regression detector: ``material.model = 'elastic'`` gives the outputs of the solver before the Prony and
    fluid-core terms existed (reference written by that version; bit-identical on the machine that wrote it,
    compared to 1e-12 so that another BLAS/XLA build still passes)."""
    ref = np.load(GOLDEN)
    ds = run_dynamic(load_config(preset="dynamic", overrides=CASES[case]), progress=False)
    for key in ref.files:
        name, var = key.split("/")
        var = {"base_patch_pressure": "base_sensor_pressure"}.get(var, var)  # renamed since the reference was written
        if name != case:
            continue
        scale = max(np.abs(ref[key]).max(), 1e-300)
        np.testing.assert_allclose(ds[var].values, ref[key], rtol=0, atol=1e-12 * scale, err_msg=var)
