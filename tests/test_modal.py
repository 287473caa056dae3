"""Reduced-order (modal + contact) solver: step, basis, limits, contact solve, run-loop integration."""
import re

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import quad

from ridgedyn.config import ConfigError, load_config
from ridgedyn.physics.contact import STICK
from ridgedyn.solvers.run import build_any_setup, run_dynamic, summarize
from ridgedyn.fem.assembly import condense, natural_frequencies
from ridgedyn.fem.model import build_model
from ridgedyn.solvers.modal.basis import build_basis
from ridgedyn.physics.held_modes import active_reduction as reduction
from ridgedyn.solvers.modal.stepping import OscillatorStep

SMALL = {"geometry.n_ridges": 4, "dynamic.solver": "modal"}


pytestmark = pytest.mark.usefixtures("modal_cache")


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={**SMALL, **kw})


@pytest.fixture(scope="module")
def small_model():
    return build_model(_cfg())


# ------------------------------------------------------------------------------------------ the step
@pytest.mark.parametrize("hold", ["constant", "linear"])
@pytest.mark.parametrize("w,c", [(2 * np.pi * 800.0, 0.0), (2 * np.pi * 3000.0, 2 * 0.3 * 2 * np.pi * 3000.0),
                                 (0.0, 0.0), (2 * np.pi * 50.0, 2 * 3.0 * 2 * np.pi * 50.0)],
                         ids=["undamped", "damped", "rigid", "overdamped"])
def test_oscillator_step_is_exact_and_books_work_and_damping(hold, w, c):
    """One step against the closed form by quadrature of the Duhamel integral: state, damping loss, force work."""
    h, q0, v0, g0, g1 = 1e-4, 1e-6, -2e-3, 0.7, -0.3
    st = OscillatorStep.build(np.array([w]), np.array([c]), h, hold)
    g = (lambda t: g0 + (g1 - g0) * t / h) if hold == "linear" else (lambda t: g1)
    lam = np.roots([1.0, c, w * w]).astype(complex)

    def qv(t):  # exact solution by variation of constants with the impulse response
        A = np.array([[1.0, 1.0], lam]) if abs(lam[0] - lam[1]) > 1e-9 * max(abs(lam[0]), 1) else None
        if A is None:  # repeated root (incl. the rigid mode): augmented-matrix exponential as the reference
            from scipy.linalg import expm
            F = np.array([[0, 1.0], [-w * w, -c]])
            x = expm(F * t) @ [q0, v0]
            xi = [quad(lambda s, j=j: (expm(F * (t - s)) @ [0, 1.0])[j] * g(s), 0, t, limit=200)[0] for j in (0, 1)]
            return x + np.array(xi)
        a = np.linalg.solve(A, [q0, v0])
        x = np.real(np.array([a @ np.exp(lam * t), a @ (lam * np.exp(lam * t))]))
        imp = lambda s, j: np.real(np.sum((lam ** j) * np.exp(lam * (t - s)) / np.array([lam[0] - lam[1], lam[1] - lam[0]])))  # noqa: E731
        return x + np.array([quad(lambda s, j=j: imp(s, j) * g(s), 0, t, limit=200)[0] for j in (0, 1)])

    q1, v1, _ = st.free(np.array([q0]), np.array([v0]), np.zeros((1, 0)), np.array([g0]))
    q1 = float(q1[0] + st.B1[0, 0] * g1)
    v1 = float(v1[0] + st.B1[0, 1] * g1)
    ref = qv(h)
    np.testing.assert_allclose([q1, v1], ref, rtol=1e-7, atol=1e-14)
    D, Dv, Wk = st.losses_and_work(np.array([q0]), np.array([v0]), np.zeros((1, 0)), np.array([g0]), np.array([g1]))
    assert float(Dv) == 0.0                                  # an elastic skin has no viscous loss
    D_ref = quad(lambda t: c * qv(t)[1] ** 2, 0, h, limit=200)[0]
    W_ref = quad(lambda t: g(t) * qv(t)[1], 0, h, limit=200)[0]
    np.testing.assert_allclose([float(D), float(Wk)], [D_ref, W_ref], rtol=1e-6, atol=1e-16)
    # the exact energy identity of the step: dE = W - D
    dE = 0.5 * (v1 ** 2 - v0 ** 2) + 0.5 * w * w * (q1 ** 2 - q0 ** 2)
    assert dE == pytest.approx(float(Wk) - float(D), rel=1e-9, abs=1e-18)


# ------------------------------------------------------------------------------------------ the basis
def test_modes_are_the_lumped_mass_modes_and_residual_completes_the_static_flexibility(small_model, tmp_path):
    fe = small_model.fe
    T, ma, _ = reduction(small_model, False, 1e-3)
    load = np.arange(0, 40, 3)
    obs = sp.csr_matrix(np.eye(T.shape[1])[[1, 7]])
    b = build_basis(fe.K, ma, T, load, obs, 8000.0, cache_dir=None)
    f_ref = natural_frequencies(fe.K, fe.M_lumped, small_model.free, b.n_modes + 1)
    np.testing.assert_allclose(b.omega / (2 * np.pi), f_ref[:b.n_modes], rtol=1e-9)
    assert f_ref[b.n_modes - 1] <= 8000.0 < f_ref[b.n_modes]           # every mode below the cutoff, no more
    # static flexibility at the load DOFs = modal part + residual, against the Schur complement's inverse
    full = (b.phi_L / b.omega ** 2) @ b.phi_L.T + b.G
    dofs = small_model.free[load]
    flex = np.linalg.inv(condense(fe.K, dofs, small_model.base).S)
    np.testing.assert_allclose(full, flex, rtol=1e-8, atol=1e-10 * np.abs(flex).max())
    assert np.linalg.eigvalsh(b.G).min() > -1e-10 * np.abs(b.G).max()  # the truncated modes' flexibility is PSD


@pytest.mark.parametrize("force", [False, True], ids=["clamped", "force-mode"])
def test_spectrum_slices_find_every_mode_below_the_cutoff_once(small_model, force):
    """Windows of 8 modes (20 or more slices, each its own shifted LU) against one dense generalised
    eigen-solve: the same frequencies, none missed or repeated, mass-orthonormal across the cuts, and a
    rigid core's mode exactly zero in force mode (where the first window is shifted)."""
    import scipy.linalg as sla
    from ridgedyn.solvers.modal.basis import modes_below

    fe = small_model.fe
    T, ma, _ = reduction(small_model, force, 1e-3)
    Ka = sp.csr_matrix(T.T @ fe.K @ T)
    rng = np.random.default_rng(3)
    bvec = np.zeros(Ka.shape[0])
    bvec[rng.choice(bvec.size, 40, replace=False)] = 1.0
    # a low-rank stiffness (as a fluid core's) with the base clamped; none on the floating core's rigid mode
    lowrank = [] if force else [(0.05 * fe.K.diagonal().max(), bvec)]
    cutoff = 20000.0
    shift = (1e-3 * 2 * np.pi * cutoff) ** 2 if force else 0.0
    w, Phi = modes_below(Ka, ma, cutoff, shift, lowrank, slice_modes=8)
    Kd = Ka.toarray() + sum(k * np.outer(b, b) for k, b in lowrank)
    ref = np.sqrt(np.clip(sla.eigh(Kd, np.diag(ma), eigvals_only=True, subset_by_index=[0, w.size + 1]), 0, None))
    assert w.size > 20 * 8                                               # many windows, not one
    assert ref[w.size - 1] <= 2 * np.pi * cutoff < ref[w.size]
    np.testing.assert_allclose(w[int(force):], ref[int(force):w.size], rtol=1e-9)
    if force:
        # the dense solve's rigid mode is zero to its round-off, eps times the spectral radius
        radius = np.linalg.norm(Kd, np.inf) / ma.min()                   # Gershgorin bound on max eigenvalue
        assert w[0] == 0.0 and ref[0] ** 2 < np.finfo(float).eps * radius   # measured 0.012
    np.testing.assert_allclose(Phi.T @ (ma[:, None] * Phi), np.eye(w.size), atol=1e-10)


def test_a_mode_that_fails_its_residual_check_raises(small_model, monkeypatch):
    """The eigen-solve's result is checked, not trusted: a backward-error bound below what it reaches raises."""
    import ridgedyn.solvers.modal.basis as basis

    fe = small_model.fe
    T, ma, _ = reduction(small_model, False, 1e-3)
    Ka = sp.csr_matrix(T.T @ fe.K @ T)
    monkeypatch.setattr(basis, "EIG_BACKWARD_MAX", 1e-30)
    with pytest.raises(RuntimeError, match="backward error"):
        basis.modes_below(Ka, ma, 4000.0)


def test_low_rank_stiffness_enters_modes_and_residual(small_model):
    """A rank-1 stiffness kappa b b^T (a lumped fluid core) through Sherman-Morrison = the assembled sum."""
    fe = small_model.fe
    T, ma, _ = reduction(small_model, False, 1e-3)
    na = T.shape[1]
    rng = np.random.default_rng(1)
    bvec = np.zeros(na)
    idx = rng.choice(na, 30, replace=False)
    bvec[idx] = rng.standard_normal(30)
    kappa = 0.2 * fe.K.diagonal().max()
    load = np.arange(0, 40, 5)
    obs = sp.csr_matrix(np.eye(na)[[3]])
    a = build_basis(fe.K, ma, T, load, obs, 6000.0, lowrank=[(kappa, bvec)], cache_dir=None)
    bs = sp.csr_matrix(bvec[:, None])
    K_full = T @ (T.T @ fe.K @ T + kappa * (bs @ bs.T)) @ T.T
    ref = build_basis(K_full, ma, T, load, obs, 6000.0, cache_dir=None)
    plain = build_basis(fe.K, ma, T, load, obs, 6000.0, cache_dir=None)
    np.testing.assert_allclose(a.omega, ref.omega, rtol=1e-9)
    np.testing.assert_allclose(a.G, ref.G, rtol=1e-7, atol=1e-9 * np.abs(ref.G).max())
    assert a.omega[0] > plain.omega[0] * (1 + 1e-6)                      # the extra stiffness does something


def test_basis_is_cached_under_a_key_of_what_it_depends_on(small_model, tmp_path):
    fe = small_model.fe
    T, ma, _ = reduction(small_model, False, 1e-3)
    load = np.arange(0, 20, 2)
    obs = sp.csr_matrix(np.eye(T.shape[1])[[0]])
    a = build_basis(fe.K, ma, T, load, obs, 5000.0, cache_dir=tmp_path)
    b = build_basis(fe.K, ma, T, load, obs, 5000.0, cache_dir=tmp_path)
    assert not a.cached and b.cached and a.key == b.key
    np.testing.assert_array_equal(a.G, b.G)
    c = build_basis(fe.K, ma, T, load, obs, 6000.0, cache_dir=tmp_path)
    d = build_basis(fe.K * 1.01, ma, T, load, obs, 5000.0, cache_dir=tmp_path)
    assert not c.cached and not d.cached and len({a.key, c.key, d.key}) == 3


# ------------------------------------------------------------------------------------------ limits
def test_undamped_frictionless_free_vibration_is_exact(small_model):
    """No contact, no damping: each mode's coordinate is q0 cos(w t) to round-off, the energy is constant."""
    cfg = _cfg(**{"dynamic.damping_ratio": 0.0, "dynamic.duration": 0.01, "dynamic.chunk_samples": 50,
                  "dynamic.sampling": "instant"})   # values at the sample times (the means: tests/test_sampling.py)
    su = build_any_setup(cfg, small_model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)     # surface far above
    q0 = np.zeros(su.basis.n_modes)
    q0[0], q0[5] = 1e-6, 3e-7
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(q0=q0), progress=False)
    E = ds["kinetic"].values + ds["strain"].values
    assert np.abs(E - E[0]).max() < 1e-12 * E[0]
    assert (ds["contact_state"].values == 0).all() and float(np.abs(ds["normal_force"].values).max()) == 0.0
    # the probe stress is linear in q: sxx(t) = a cos(w0 t) + b cos(w5 t) exactly
    t = ds["time"].values
    w = su.basis.omega
    s = ds["probe_sxx"].values[:, 0]
    A = np.column_stack([np.cos(w[0] * t), np.cos(w[5] * t)])
    coef = np.linalg.lstsq(A, s, rcond=None)[0]
    assert np.abs(A @ coef - s).max() < 1e-9 * np.abs(s).max()


def test_static_indentation_matches_the_explicit_solver(small_model):
    """No sliding: both solvers settle to the same static contact (modal: exact statics by the residual flexibility)."""
    ov = {"scan.velocity": 0.0, "dynamic.duration": 0.012, "loading.ramp_time": 3e-3, "dynamic.damping_ratio": 0.3}
    m = run_dynamic(_cfg(**ov), model=small_model, progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), model=small_model, progress=False)
    for k in ("normal_force", "pressure", "base_sensor_pressure"):
        assert float(m[k][-1]) == pytest.approx(float(e[k][-1]), rel=2e-4), k
    np.testing.assert_allclose(m["probe_syy"].values[-1], e["probe_syy"].values[-1], rtol=2e-3)


# ------------------------------------------------------------------------------------------ stick-slip run
@pytest.fixture(scope="module")
def stick_slip(small_model):
    cfg = _cfg(**{"friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.02,
                  "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3, "dynamic.modal_dt": 12.5e-6})
    su = build_any_setup(cfg, small_model)
    return cfg, su, run_dynamic(cfg, setup=su, progress=False)


def test_energy_balance_closes_to_round_off(stick_slip):
    cfg, su, ds = stick_slip
    s = summarize(ds)
    assert s["slip_events"] > 0 and 0 < s["stick_fraction"] < 1
    assert s["friction_dissipated"] > 0 and s["damping_dissipated"] > 0
    e0 = float(ds.attrs["initial_energy"])
    ident = ds["kinetic"] + ds["strain"] + ds["damping_dissipated"] - ds["body_work"] - e0
    assert float(np.abs(ident).max()) < 1e-9 * s["friction_dissipated"]
    assert s["energy_balance_error"] < 1e-9
    assert np.diff(ds["friction_dissipated"].values).min() >= -1e-12 * s["friction_dissipated"]
    # the end-force hold loses 1/2 df.G.df per step (booked as impact): small and positive
    assert 0 < s["impact_fraction"] < 0.1


def test_contact_residual_is_reported_and_bounded(stick_slip):
    cfg, su, ds = stick_slip
    r = ds["solver_residual"].values
    fn = float(ds["normal_force"].values.max())
    assert r.shape == ds["time"].shape and np.isfinite(r).all()
    assert r.max() <= cfg.dynamic.modal_tol * fn * 1.0001 + 1e-30
    assert ds["solver_iterations"].values.max() < cfg.dynamic.modal_max_iter
    assert summarize(ds)["max_penetration"] < 1e-9 * float(cfg.loading.indentation)   # measured 5e-11 of it


def test_the_single_precision_inverse_gives_the_double_precision_run(stick_slip, small_model):
    """The default single-precision carried inverse only preconditions the Newton step: the same stick-slip
    run with ``dynamic.modal_inverse = "double"`` has the same contact states at every sample and the same
    forces (measured 2.2e-8 / 4.1e-8 of the peak normal / friction force after 1600 steps, the residual
    tolerance amplified by the dynamics), with fewer iterations (1.13 against 1.91 a step)."""
    cfg, su, ds = stick_slip
    assert cfg.dynamic.modal_inverse == "single" and su.system.inverse_dtype == "float32"
    cfg_d = cfg.replace(**{"dynamic.modal_inverse": "double"})
    su_d = build_any_setup(cfg_d, small_model)
    assert su_d.system.inverse_dtype == "float64"
    dd = run_dynamic(cfg_d, setup=su_d, progress=False)
    assert np.array_equal(ds["contact_state"].values, dd["contact_state"].values)
    for v in ("normal_force", "friction_force", "pressure"):
        assert float(np.abs(ds[v] - dd[v]).max()) < 3e-7 * float(np.abs(dd[v]).max()), v
    assert float(dd["solver_iterations"].mean()) < float(ds["solver_iterations"].mean())


def test_sticking_node_follows_the_surface_to_round_off(stick_slip):
    import equinox as eqx
    import jax

    cfg, su, ds = stick_slip
    sysm = su.system
    t = ds["time"].values
    cand = np.nonzero((t > 5e-3) & (ds["contact_state"].values == STICK).any(axis=1))[0]
    assert cand.size, "no sticking node while sliding"
    n_pre = int(cand[0]) * su.n_sub - 8                # a few steps before a sampled stick, while sliding
    st = eqx.filter_jit(lambda s: jax.lax.fori_loop(0, n_pre, lambda i, q: sysm.step(q), s))(sysm.initial_state())
    step = eqx.filter_jit(lambda s: sysm.step(s))
    n = su.candidates.size
    X0, Y0 = np.asarray(sysm.X0)[su.candidates], np.asarray(sysm.Y0)[su.candidates]
    assert not sysm.slotted and sysm.W.shape == (2 * n, 2 * n)
    wtt = np.diag(np.asarray(sysm.W))[:n]        # tangential compliance of each candidate in the step (m/N)
    n_stick = 0
    for _ in range(24):
        new = step(st)
        uL0 = np.asarray(sysm.load_displacement(st))
        uL1 = np.asarray(sysm.load_displacement(new))
        x0, x1, y1 = X0 + uL0[:n], X0 + uL1[:n], Y0 + uL1[n:2 * n]
        t0, t1 = float(st.n) * su.dt, float(new.n) * su.dt
        dsft = float(sysm.scan.position(t1)) - float(sysm.scan.position(t0))
        state = np.asarray(new.cstate)[su.candidates]
        stick = state == STICK
        n_stick += stick.sum()
        # the node keeps its surface material point: x1 - x0 = ds to the solve's tolerance. A sticking node's
        # tangential residual is Rt = d / W_tt, so its slip d is at most resid W_tt, plus round-off (|ds| ~ 0.25 um).
        # Measured: d = 0.997 resid W_tt (3.8e-16 m) on the step a node first sticks, where the Newton iteration
        # stops at the tolerance; 5e-20 m on the later steps, where one iteration reaches round-off.
        d = np.abs(x1[stick] - (x0[stick] + dsft))
        assert np.all(d <= float(new.resid) * wtt[stick] * (1 + 1e-6) + 1e-12 * abs(dsft) + 1e-20)
        ys = float(sysm.level(t1)) - np.asarray(sysm.surface.height(x1 - float(sysm.scan.position(t1))))
        # touching nodes on the surface to the solve's tolerance (measured 2e-17 m, 1e-11 of the indentation)
        assert np.all(np.abs(y1[state > 0] - ys[state > 0]) <= 1e-9 * float(cfg.loading.indentation))
        assert np.all(y1 <= ys + 1e-9 * float(cfg.loading.indentation))
        st = new
    assert n_stick > 0


# ------------------------------------------------------------------------------------------ the default step
@pytest.mark.parametrize("rate,n_sub", [(20000.0, 8), (40000.0, 8), (2000.0, 80), (2200.0, 73), (1.0, 160000)])
def test_the_default_step_is_the_converged_step_at_any_sample_rate(rate, n_sub):
    """``modal_dt = 0``: at most 6.25 us and at least 8 steps a sample (8 a sample alone was 62.5 us at 2 kHz)."""
    from ridgedyn.solvers.modal.setup import DEFAULT_DT, substeps

    assert substeps(rate, 0.0) == n_sub
    assert 1.0 / rate / n_sub <= DEFAULT_DT * (1 + 1e-12)
    assert substeps(rate, 1.0 / rate) == 1 and substeps(20000.0, 5e-6) == 10    # an explicit modal_dt: rounded down


def test_a_slower_record_is_the_block_mean_of_the_faster_one(small_model):
    """At 2 kHz the default step stays 6.25 us, so its interval means are the 20 kHz record's 10-sample block means.

    With 8 steps a sample (62.5 us) the 60-500 Hz band power of the default preset was 32 % low against them.
    """
    ov = {"dynamic.duration": 0.01}
    fast = run_dynamic(_cfg(**ov), setup=build_any_setup(_cfg(**ov), small_model), progress=False)
    slow_cfg = _cfg(**ov, **{"dynamic.sample_rate": 2000.0})
    slow = run_dynamic(slow_cfg, setup=build_any_setup(slow_cfg, small_model), progress=False)
    assert float(slow.attrs["dt"]) == pytest.approx(6.25e-6, rel=1e-12)
    for name in ("pressure", "normal_force", "friction_force"):
        x = fast[name].values
        blocks = x[:x.size // 10 * 10].reshape(-1, 10).mean(axis=1)
        np.testing.assert_allclose(slow[name].values, blocks, rtol=1e-9, atol=1e-12 * np.abs(x).max())


def test_the_progress_bar_counts_the_duration_rounded_to_whole_samples(small_model, capsys):
    """10 ms at 350 Hz runs 4 samples (11.4 ms): the bar's total is that span (a 10 ms total broke tqdm's format)."""
    cfg = _cfg(**{"dynamic.duration": 0.01, "dynamic.sample_rate": 350.0})
    import warnings

    from tqdm import TqdmWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", TqdmWarning)       # the bar's count never passes its total
        ds = run_dynamic(cfg, setup=build_any_setup(cfg, small_model), progress=True)
    assert ds.sizes["time"] == 4
    assert "11.43/11.43 ms" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------ inputs
@pytest.mark.parametrize("over,match", [
    ({"dynamic.modal_dt": 1e-4}, r"dynamic\.modal_dt must be in \[0, 5e-05\]"),
    ({"dynamic.mass_scaling_dt": 1e-6}, r"dynamic\.mass_scaling_dt must be 0 with dynamic\.solver = 'modal'"),
])
def test_bad_modal_inputs_are_config_errors(small_model, over, match):
    with pytest.raises(ConfigError, match=match):
        build_any_setup(_cfg(**over), small_model)


@pytest.mark.parametrize("key,val", [("dynamic.solver", "implicit"), ("dynamic.modal_cutoff", 0.0),
                                     ("dynamic.modal_dt", -1e-6), ("dynamic.modal_reach", -1.0)])
def test_modal_keys_are_validated(key, val):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config(overrides={key: val})


def test_a_contact_node_outside_the_reach_that_touches_stops_the_run(small_model):
    """Only nodes within dynamic.modal_reach enter the contact solve; any other that touches is an error."""
    from ridgedyn.errors import NumericalBlowUp

    cfg = _cfg(**{"dynamic.modal_reach": 1e-9, "geometry.ridge_profile": "rounded", "contact.nodes": "surface",
                  "geometry.tip_radius": 40e-6, "loading.indentation": 150e-6, "dynamic.duration": 0.006,
                  "loading.ramp_time": 2e-3})
    from ridgedyn.physics.preflight import LargeStrainWarning

    with pytest.raises(NumericalBlowUp, match="modal_reach") as err, pytest.warns(LargeStrainWarning):   # 8.4 % of slab
        run_dynamic(cfg, progress=False)
    msg = str(err.value)     # the cause found, alone (the message had listed all three possible ones)
    assert re.search(r"outside dynamic\.modal_reach = 1e-09 m touched the surface \([0-9.e-]+ m into it\)", msg)
    assert "modal_max_iter" not in msg and "kinetic energy" not in msg


def test_a_contact_solve_left_unconverged_stops_the_run(small_model):
    """One Newton iteration a step cannot follow a stick-slip run: the step whose residual is left far
    from the tolerance stops the run with an error naming dynamic.modal_max_iter (no silent answer)."""
    from ridgedyn.errors import NumericalBlowUp

    cfg = _cfg(**{"friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.01,
                  "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3, "dynamic.modal_max_iter": 1})
    with pytest.raises(NumericalBlowUp, match="modal_max_iter") as err:
        run_dynamic(cfg, setup=build_any_setup(cfg, small_model), progress=False)
    msg = str(err.value)
    assert re.search(r"the contact solve left [0-9.e+-]+ N of [0-9.e+-]+ N unresolved after dynamic\.modal_max_iter = 1 "
                     r"iterations\.", msg)
    assert "modal_reach" not in msg and "kinetic energy" not in msg


def test_the_sub_linear_friction_law_converges_and_matches_the_explicit_solver(small_model):
    """The sub-linear local law (m = 0.6), whose slope grows without bound at a patch's edge: the capped
    slope keeps the Newton iteration converging, and the run matches the explicit one."""
    ov = {"friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "friction.pressure_exponent": 0.6,
          "contact.nodes": "surface", "surface.kind": "sine", "surface.amplitude": 1e-6,
          "surface.wavelength": 0.4e-3, "scan.velocity": 0.04, "dynamic.duration": 0.015,
          "loading.ramp_time": 2e-3, "scan.ramp_time": 1e-3}
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    sm, se = summarize(m), summarize(e)
    assert float(m["solver_residual"].max()) < 1e-9 * sm["mean_normal_force"]
    # measured (full slip in both): Fn -3.9e-5, Ft +3.7e-4; 2.25 iterations a step on average, at most 12
    assert sm["mean_normal_force"] == pytest.approx(se["mean_normal_force"], rel=1e-3)
    assert sm["mean_friction_force"] == pytest.approx(se["mean_friction_force"], rel=5e-3)


def test_force_control_rigid_core_carries_the_load_and_matches_the_explicit_core(small_model):
    """Force mode: the rigid core (an exactly integrated rigid-body mode) settles where the explicit solver's does."""
    ov = {"loading.mode": "force", "loading.normal_force": 0.2, "scan.velocity": 0.0, "dynamic.duration": 0.015,
          "loading.ramp_time": 3e-3, "dynamic.damping_ratio": 0.3, "geometry.n_ridges": 2}
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    su = build_any_setup(_cfg(**ov))
    assert su.basis.omega[0] == 0.0                       # the core's rigid mode
    assert float(m["normal_force"][-1]) == pytest.approx(0.2, rel=1e-3)
    assert float(m["core_position"][-1]) == pytest.approx(float(e["core_position"][-1]), rel=2e-3)
    assert float(m["pressure"][-1]) == pytest.approx(float(e["pressure"][-1]), rel=2e-3)
    s = summarize(m)
    assert s["energy_balance_error"] < 1e-6
