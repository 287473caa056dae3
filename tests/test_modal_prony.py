"""Prony (viscoelastic) skin in the modal solver: the residual's creep, relaxation and creep against the
explicit solver, and an energy balance that books the viscous dissipation to round-off."""
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.physics.viscoelastic import from_material
from ridgedyn.solvers.modal.creep import ResidualCreep
from ridgedyn.solvers.run import build_any_setup, run_dynamic, summarize

SMALL = {"geometry.n_ridges": 2, "dynamic.solver": "modal", "material.model": "prony", "dynamic.damping_ratio": 0.0}


pytestmark = pytest.mark.usefixtures("modal_cache")


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={**SMALL, **kw})


@pytest.fixture(scope="module")
def series():
    return from_material(_cfg().material)


# ------------------------------------------------------------------------------------------ the residual's creep
def _creep_history(series, dt, n_steps, f=1.0):
    """Effective load f_E(t_j) (scalar load f applied at t = 0 and held), from the exact step maps."""
    cr = ResidualCreep.build(series, dt)
    k, f0 = jnp.zeros((series.g.size, 1)), jnp.zeros(1)
    f1 = jnp.full(1, f)
    out = []
    for _ in range(n_steps):
        out.append(float((cr.gamma * f1 + cr.free(k, f0))[0]))
        k, f0 = cr.advance(k, f0, f1), f1
    return np.array(out)


def test_residual_creep_is_the_inverse_of_the_relaxation(series):
    """Constant load from t = 0: the creep history f_E(t) obeys the relaxation convolution
    ``f = g(t) f_E(0+) + int_0^t g(t - s) f_E'(s) ds`` (an independent check: quadrature against
    :meth:`PronySeries.relaxation`), starts at f and ends at f / g_inf."""
    dt, n = 2e-4, 2000                                  # 0.4 s, covering the 4 ms and 70 ms arms
    fE = np.concatenate([[1.0], _creep_history(series, dt, n)])   # f_E(0+) = f: the dashpots are rigid at the jump
    t = dt * np.arange(n + 1)
    assert fE[1] == pytest.approx(1.0, rel=0.1)         # one step in: barely crept
    rate = np.gradient(fE, t)
    for j in (50, 400, 2000):
        conv = series.relaxation(t[j]) * 1.0 + np.trapezoid(series.relaxation(t[j] - t[:j + 1]) * rate[:j + 1], t[:j + 1])
        assert conv == pytest.approx(1.0, rel=2e-3), j   # trapezoid on 2e-4 s steps: measured < 5e-4
    long = _creep_history(series, 50.0, 3)             # steps far beyond the longest time constant
    assert long[-1] == pytest.approx(1.0 / series.g_inf, rel=1e-9)
    assert ResidualCreep.build(series, 1e-12).gamma == pytest.approx(1.0, abs=1e-9)


def test_residual_creep_steps_compose_and_book_energy_exactly(series):
    """Two steps of dt equal one of 2 dt at constant load; stored energy + loss = work of the held force."""
    G = np.array([[2.0, 0.3], [0.3, 1.0]]) * 1e-6       # a small SPD residual flexibility (m/N)
    f1 = jnp.array([0.4, -0.1])
    k0 = jnp.asarray(np.random.default_rng(0).standard_normal((series.g.size, 2)) * 1e-2)
    f0 = jnp.array([0.1, 0.05])
    one, half = ResidualCreep.build(series, 6e-3), ResidualCreep.build(series, 3e-3)
    k_two = half.advance(half.advance(k0, f0, f1), f1, f1)
    np.testing.assert_allclose(one.advance(k0, f0, f1), k_two, rtol=1e-12, atol=1e-15)
    cr = one
    Gj = jnp.asarray(G)
    img = lambda a: a @ Gj  # noqa: E731  (G symmetric: rows of k map to rows of G k)
    fE0 = cr.effective(f0, k0)
    k1 = cr.advance(k0, f0, f1)
    fE1 = cr.gamma * f1 + cr.free(k0, f0)
    np.testing.assert_allclose(fE1, cr.effective(f1, k1), rtol=1e-12)
    kp, fEp = k0 + cr.g[:, None] * (f1 - f0)[None, :], fE0 + (f1 - f0)     # just after the jump
    E = lambda fE, k: sum(cr.stored(fE, Gj @ fE, k, img(k)))  # noqa: E731
    loss = cr.loss(k0, img(k0), f0, Gj @ f0, f1, Gj @ f1)
    work = float(f1 @ (Gj @ (fE1 - fEp)))               # the held force over the creep of the step
    assert float(E(fE1, k1) - E(fEp, kp) + loss) == pytest.approx(work, rel=1e-9)
    assert float(loss) > 0
    el = ResidualCreep.build(None, 1e-5)
    np.testing.assert_array_equal(el.free(jnp.zeros((0, 2)), f0), 0.0)
    assert el.gamma == 1.0 and float(el.loss(jnp.zeros((0, 2)), jnp.zeros((0, 2)), f0, f0, f1, f1)) == 0.0


# ------------------------------------------------------------------------------------------ against the explicit solver
def test_relaxation_under_a_held_indentation_matches_the_explicit_solver():
    """Indent, hold: the contact force relaxes (4 ms arm) identically in both solvers."""
    ov = {"scan.velocity": 0.0, "dynamic.duration": 0.015, "loading.ramp_time": 2e-3, "dynamic.sample_rate": 10000.0}
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    t = m["time"].values
    fm, fe = m["normal_force"].values, e["normal_force"].values
    late = t >= 4e-3
    assert fm[late][-1] < 0.75 * fm[t >= 2e-3][0]                 # it does relax (measured to 0.38)
    np.testing.assert_allclose(fm[late], fe[late], rtol=1e-2)      # measured 4.6e-3: the undamped ringing
    ms = lambda a: a[late][:100].reshape(10, 10).mean(axis=1)  # noqa: E731  (1 ms means: the relaxation itself)
    np.testing.assert_allclose(ms(fm), ms(fe), rtol=2e-3)          # measured 5.5e-4
    np.testing.assert_allclose(ms(m["pressure"].values), ms(e["pressure"].values), rtol=2e-3)
    sm, se = summarize(m), summarize(e)
    assert sm["viscous_dissipated"] == pytest.approx(se["viscous_dissipated"], rel=1e-4)   # measured 2.6e-6


def test_creep_of_the_force_controlled_core_matches_the_explicit_solver():
    """Force control: under a held load the rigid core creeps (the residual flexibility's creep carries it)."""
    ov = {"loading.mode": "force", "loading.normal_force": 0.2, "scan.velocity": 0.0, "dynamic.duration": 0.015,
          "loading.ramp_time": 2e-3, "dynamic.sample_rate": 10000.0}
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    t = m["time"].values
    cm, ce = m["core_position"].values, e["core_position"].values
    i4 = np.searchsorted(t, 4e-3)
    assert cm[-1] > 1.3 * cm[i4]                                   # it creeps (measured 1.74x)
    np.testing.assert_allclose(cm[i4:], ce[i4:], rtol=2e-3)        # measured 6.2e-4
    assert float(m["normal_force"].values[-10:].mean()) == pytest.approx(0.2, rel=5e-3)   # measured 1.6e-3 (ringing)


# ------------------------------------------------------------------------------------------ energy
def test_energy_balance_books_the_viscous_dissipation_to_round_off():
    cfg = _cfg(**{"friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.02,
                  "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3})
    su = build_any_setup(cfg)
    assert su.system.stepper.n_visc == 3 and su.system.creep.gamma > 1.0
    ds = run_dynamic(cfg, setup=su, progress=False)
    s = summarize(ds)
    assert s["slip_events"] > 0
    visc = ds["viscous_dissipated"].values
    assert visc[-1] > 0.01 * s["friction_dissipated"] and np.diff(visc).min() >= 0   # measured 4.5 %
    # the arms' work is what they store plus what they dissipate
    np.testing.assert_allclose(ds["viscous_work"].values, ds["viscous_stored"].values + visc,
                               rtol=1e-9, atol=1e-12 * visc[-1])
    assert s["energy_balance_error"] < 1e-9
    assert s["energy_identity_error"] < 1e-9
