"""Fluid-filled core in the modal solver: skin-on-fluid natural frequencies, static equilibrium, sliding
against the explicit solver, energy."""
import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics import fluid_core
from ridgedyn.solvers.run import build_any_setup, run_dynamic, summarize

BASE = {"geometry.n_ridges": 2, "core.model": "fluid", "dynamic.solver": "modal"}


pytestmark = pytest.mark.usefixtures("modal_cache")


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={**BASE, **kw})


def _free_vibration(bulk, n_periods, substeps=0):
    cfg = _cfg(**{"core.fluid_bulk_modulus": bulk, "dynamic.damping_ratio": 0.0, "dynamic.sample_rate": 40000.0,
                  "output.field_rate": 40000.0, "dynamic.chunk_samples": 2000,
                  "dynamic.modal_dt": 1 / 40000 / substeps if substeps else 0.0})
    model = build_model(cfg)
    f_ref, modes = fluid_core.skin_modes(model, cfg.core, 1, lumped=True, return_modes=True)
    f1 = float(f_ref[0])
    cfg = cfg.replace(**{"dynamic.duration": n_periods / f1})
    su = build_any_setup(cfg, model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)          # the surface out of reach
    u0 = modes[:, 0] * 1e-6 / np.abs(modes[:, 0]).max()
    q0 = su.basis.field_q.T @ (np.asarray(model.fe.M_lumped) * u0)   # mass-normalised: q = Phi^T M u
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(q0=q0), progress=False)
    p, t = ds["pressure"].values, ds["time"].values
    i = np.nonzero((p[:-1] < 0) & (p[1:] >= 0))[0]
    tc = t[i] - p[i] * (t[i + 1] - t[i]) / (p[i + 1] - p[i])
    E = ds["kinetic"].values + ds["strain"].values
    return f1, 1.0 / np.mean(np.diff(tc)), (E[-1] - E[0]) / E[0], ds


@pytest.mark.filterwarnings("ignore::ridgedyn.solvers.explicit.setup.AcousticCompactnessWarning")
def test_bobbing_on_a_soft_fluid_is_the_mode_of_ridgedyn_modes_and_loses_energy_at_first_order():
    """Soft fluid: the lowest mode is the skin bobbing on the fluid spring (81 Hz), carried by the pressure
    load alone (the skin's own modes have a rigid translation there). Its frequency is exact; holding the
    pressure over each step dissipates ``kappa ds^2 / 2`` per step, a numerical damping ``~ w dt / 4``
    that halves with dt (measured: -4.9 % / -2.5 % of the energy over 20 periods at 1.56 / 0.78 us)."""
    f1, f, drift, ds = _free_vibration(1e3, 20, substeps=16)
    assert f == pytest.approx(f1, rel=1e-5)                   # measured -7.8e-8
    assert ds["fluid_energy"].values.max() > 0.99 * (ds["kinetic"].values[0] + ds["strain"].values[0])
    f1, f_half, drift_half, _ = _free_vibration(1e3, 20, substeps=32)
    assert -0.08 < drift < -0.02
    assert drift / drift_half == pytest.approx(2.0, rel=0.05)  # first order in dt (measured 1.98)


def test_skin_on_water_rings_at_the_mode_of_ridgedyn_modes():
    """Water (2.2 GPa): the lowest mode nearly preserves the volume (1796 Hz); the modal run rings at it. The
    held pressure's numerical loss is again first order (measured -7.5 % of the energy over 20 periods at
    1.56 us, an equivalent damping ratio of 3e-4)."""
    f1, f, drift, _ = _free_vibration(2.2e9, 20, substeps=16)
    assert f == pytest.approx(f1, rel=5e-4)                   # measured 9.8e-5
    assert -0.15 < drift < 0.0


def test_static_load_is_carried_by_the_pressure_and_matches_the_explicit_solver():
    """Force control, no sliding, damped: the fluid carries the load (p A = F) and the core settles where the
    explicit solver's does."""
    ov = {"loading.mode": "force", "loading.normal_force": 0.2, "scan.velocity": 0.0, "dynamic.duration": 0.015,
          "loading.ramp_time": 3e-3, "dynamic.damping_ratio": 0.3}
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    area = float(m.attrs["core_area"])
    assert float(m["pressure"][-1]) * area == pytest.approx(0.2, rel=1e-3)
    assert float(m["normal_force"][-1]) == pytest.approx(0.2, rel=1e-3)
    assert float(m["core_position"][-1]) == pytest.approx(float(e["core_position"][-1]), rel=2e-3)
    assert float(m["pressure"][-1]) == pytest.approx(float(e["pressure"][-1]), rel=1e-3)
    assert summarize(m)["energy_balance_error"] < 1e-9


@pytest.fixture(scope="module")
def sliding():
    ov = {"geometry.n_ridges": 4, "material.model": "prony", "dynamic.damping_ratio": 0.0,
          "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.02,
          "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3}
    return run_dynamic(_cfg(**ov), progress=False), run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)


def test_sliding_on_the_fluid_matches_the_explicit_solver_and_balances_energy(sliding):
    m, e = sliding
    sm, se = summarize(m), summarize(e)
    late = m["time"].values > 8e-3
    assert m["pressure"].values[late].mean() * m.attrs["core_area"] == pytest.approx(
        m["normal_force"].values[late].mean(), rel=5e-3)
    for k in ("mean_normal_force", "mean_pressure"):
        assert sm[k] == pytest.approx(se[k], rel=0.01), k
    # over this 12 ms steady window the stick-slip phases differ; the 0.25 s run of the slow tier holds 1 %
    assert sm["mean_friction_force"] == pytest.approx(se["mean_friction_force"], rel=0.06)   # measured -3.1 %
    assert sm["energy_balance_error"] < 1e-9 and sm["energy_identity_error"] < 1e-9
    assert m["fluid_energy"].values.max() > 0 and sm["viscous_dissipated"] > 0
    assert m.attrs["core_model"] == "fluid" and m.attrs["solver"] == "modal"


def test_a_smooth_skin_whose_end_nodes_the_side_walls_hold_slides_on_the_fluid():
    """A flat (smooth) skin on the fluid core: every top node is a contact node, the two end nodes among
    them with their x-DOFs held by the side walls (in the modal solver, zero columns of the contact
    operator). They touch but carry no friction (the wall takes their tangential load) and do not move
    along x, in both solvers; pressed at rest and sliding, the solvers agree."""
    ov = {"geometry.ridge_profile": "flat", "contact.nodes": "surface", "loading.mode": "force",
          "loading.normal_force": 0.06, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2,
          "dynamic.duration": 0.012, "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3}
    rest = {**ov, "scan.velocity": 0.0, "dynamic.damping_ratio": 0.3}
    m0 = run_dynamic(_cfg(**rest), progress=False)
    e0 = run_dynamic(_cfg(**rest, **{"dynamic.solver": "explicit"}), progress=False)
    assert float(m0["pressure"][-1]) == pytest.approx(float(e0["pressure"][-1]), rel=1e-3)            # measured 1.8e-4
    assert float(m0["core_position"][-1]) == pytest.approx(float(e0["core_position"][-1]), rel=2e-3)  # measured 3.2e-4
    m = run_dynamic(_cfg(**ov), progress=False)
    e = run_dynamic(_cfg(**ov, **{"dynamic.solver": "explicit"}), progress=False)
    sm, se = summarize(m), summarize(e)
    late = m["time"].values > 6e-3
    for ds in (m, e):
        x = ds["contact_x"].values
        ends = np.isin(x, [x.min(), x.max()])
        assert ends.sum() == 2 and np.all(ds["contact_fn"].values[late][:, ends] > 0)
        assert np.all(ds["contact_ft"].values[:, ends] == 0.0)
    # in full slip (stick fraction 0 in both) the solvers agree closely: measured 1.2e-6 (Fn), 2.4e-6
    # (pressure), 1.2e-6 (friction force)
    for k in ("mean_normal_force", "mean_pressure", "mean_friction_force"):
        assert sm[k] == pytest.approx(se[k], rel=1e-4), k
    assert sm["energy_balance_error"] < 1e-9
    assert float(m["solver_residual"].max()) < 1e-9 * 0.06
