"""Fluid-filled core: static equilibrium, incompressible limit, natural frequencies, energy, dynamic runs."""
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from skfem import ElementTriP2, ElementVector, FacetBasis, LinearForm, asm

from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics import fluid_core
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, "core.model": "fluid", "dynamic.solver": "explicit",
                                                    **kw})


@pytest.fixture(scope="module")
def model():
    return build_model(_cfg())


def _operators(model, bulk):
    cfg = _cfg(**{"core.fluid_bulk_modulus": bulk})
    fe = model.fe
    free = np.setdiff1d(np.arange(fe.ndof), fluid_core.fixed_dofs(model))
    area = float(model.geometry.width) * fe.depth
    b, kappa = fluid_core.stiffness_vector(fe, bulk / fluid_core.layer_volume(area, cfg.core.fluid_thickness))
    return fe, free, area, b, kappa


def _top_pressure_load(fe, q):
    """Consistent nodal loads (N) of a uniform downward pressure ``q`` (Pa) on the top (vertical projection)."""
    fb = FacetBasis(fe.mesh, ElementVector(ElementTriP2()), facets=fe.mesh.boundaries["top"])
    return -q * fe.depth * np.asarray(asm(LinearForm(lambda v, p: v[1] * abs(p.n[1])), fb))


def _static(fe, free, b, kappa, f):
    return fluid_core.static_solve(fe.K, free, b, kappa, f)[0]


def test_volume_weights_tile_the_inner_face(model):
    dofs, w = fluid_core.volume_weights(model.fe)
    assert w.sum() == pytest.approx(model.geometry.width * model.fe.depth, rel=1e-13)
    assert np.all(model.fe.basis.doflocs[1, dofs] == 0.0)


@pytest.mark.parametrize("bulk", [1e3, 1e6, 2.2e9])
def test_static_uniform_load_is_carried_by_the_pressure(model, bulk):
    """Equilibrium: the side faces slide on the walls, so ``p A`` equals the applied load for any K_f."""
    fe, free, area, b, kappa = _operators(model, bulk)
    f = _top_pressure_load(fe, 1000.0)
    u = _static(fe, free, b, kappa, f)
    p = -kappa * (b @ u)
    assert p * area == pytest.approx(-f.sum(), rel=1e-9)
    assert p == pytest.approx(1000.0, rel=1e-9)


def test_incompressible_limit(model):
    """As K_f grows the volume change vanishes like 1/K_f and u tends to the volume-preserving solution."""
    fe, free, area, b, _ = _operators(model, 1.0)
    f = _top_pressure_load(fe, 1000.0)
    # the constrained problem (kappa = inf): K u = f + p b, b.u = 0
    u_inc, p_inc = fluid_core.static_solve(fe.K, free, b, np.inf, f)
    u_inc = u_inc[free]
    bf = b[free]
    assert p_inc * area == pytest.approx(-f.sum(), rel=1e-9)
    assert abs(bf @ u_inc) < 1e-12 * area * np.abs(u_inc).max()
    bulks = np.array([1e6, 1e7, 1e8, 1e9])
    dv, err = [], []
    for bulk in bulks:
        _, _, _, _, kappa = _operators(model, bulk)
        u = _static(fe, free, b, kappa, f)[free]
        dv.append(abs(bf @ u))
        err.append(np.abs(u - u_inc).max() / np.abs(u_inc).max())
    assert np.polyfit(np.log(bulks), np.log(dv), 1)[0] == pytest.approx(-1.0, abs=0.01)
    assert np.polyfit(np.log(bulks), np.log(err), 1)[0] == pytest.approx(-1.0, abs=0.02)
    assert err[-1] < 3e-4


def test_rank_one_modes_match_a_dense_eigensolve(model):
    fe, free, area, b, kappa = _operators(model, 1e4)
    f = fluid_core.natural_frequencies(fe.K, fe.M_lumped, free, b, kappa, 5)
    K = sp.csr_matrix(fe.K)[free][:, free].toarray() + kappa * np.outer(b[free], b[free])
    w2 = sla.eigh(K, np.diag(fe.M_lumped[free]), eigvals_only=True, subset_by_index=[0, 4])
    np.testing.assert_allclose(f, np.sqrt(w2) / (2 * np.pi), rtol=1e-9)


@pytest.mark.parametrize("bulk", [1e3, 2.2e9])
@pytest.mark.filterwarnings("ignore::ridgedyn.solvers.explicit.setup.AcousticCompactnessWarning")  # the soft fluid, on purpose
def test_free_vibration_on_the_fluid_is_the_mode_of_ridgedyn_modes(model, bulk):
    """Undamped, frictionless, surface out of reach: the explicit run oscillates at the lowest frequency of
    ``ridgedyn modes`` (same core), and its energy, fluid included, is conserved."""
    cfg = _cfg(**{"core.fluid_bulk_modulus": bulk, "dynamic.damping_ratio": 0.0, "dynamic.sample_rate": 40000.0,
                  "dynamic.chunk_samples": 2000})
    f_ref, modes = fluid_core.skin_modes(model, cfg.core, 1, lumped=True, return_modes=True)
    f1 = float(f_ref[0])
    cfg = cfg.replace(**{"dynamic.duration": 20 / f1})
    su = build_setup(cfg, model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)
    u0 = modes[:, 0] * 1e-6 / np.abs(modes[:, 0]).max()
    ds = run_dynamic(cfg, setup=su, initial_state=su.system.initial_state(u0=u0), progress=False)
    E = ds["kinetic"].values + ds["strain"].values
    assert np.abs(E - E[0]).max() / E[0] < 1e-9
    if bulk < 1e6:  # a soft fluid: the lowest mode is the skin bobbing on the fluid spring
        assert ds["fluid_energy"].values.max() > 0.5 * E[0]
    p = ds["pressure"].values
    t = ds["time"].values
    i = np.nonzero((p[:-1] < 0) & (p[1:] >= 0))[0]
    tc = t[i] - p[i] * (t[i + 1] - t[i]) / (p[i + 1] - p[i])
    f_meas = 1.0 / np.mean(np.diff(tc))
    assert f_meas == pytest.approx(f1, rel=2e-4)


@pytest.fixture(scope="module")
def sliding():
    # values at the sample times: the pressure is checked against the state's fluid energy at those times
    over = {"geometry.n_ridges": 4, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.01,
            "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3, "dynamic.sampling": "instant"}
    return {mode: run_dynamic(_cfg(**over, **extra), progress=False) for mode, extra in
            (("displacement", {}), ("force", {"loading.mode": "force", "loading.normal_force": 0.1}))}


@pytest.mark.parametrize("mode", ["displacement", "force"])
def test_sliding_on_the_fluid_core(sliding, mode):
    ds = sliding[mode]
    s = summarize(ds)
    assert ds.attrs["core_model"] == "fluid"
    late = ds["time"].values > 8e-3
    # the pressure is the fluid's, and it carries the contact load
    load = ds["normal_force"].values[late].mean()
    assert ds["pressure"].values[late].mean() * ds.attrs["core_area"] == pytest.approx(load, rel=2e-3)
    if mode == "force":
        assert load == pytest.approx(0.1, rel=1e-3)
        assert ds["core_position"].values[-1] > 0
    assert s["energy_identity_error"] < 1e-12                  # measured 3e-15 / 7e-15
    assert s["max_energy_balance_error"] < 1e-12               # elastic skin: see summarize()
    assert abs(s["impact_fraction"]) < 1e-3                   # measured -5.2e-5 / -1.7e-5
    assert s["slip_events"] > 0 and s["max_penetration"] == 0.0


def test_fluid_energy_is_p2_v_over_2k(sliding):
    ds = sliding["displacement"]
    cfg = _cfg()
    V = ds.attrs["core_area"] * cfg.core.fluid_thickness
    p = ds["pressure"].values
    # the stored energy is evaluated at the half step, the pressure at the step: equal to O(dt)
    late = ds["time"].values > 8e-3
    ref = p[late] ** 2 * V / (2 * cfg.core.fluid_bulk_modulus)
    np.testing.assert_allclose(ds["fluid_energy"].values[late], ref, rtol=1e-3)


def test_lumped_fluid_is_acoustically_compact_in_the_band():
    # water, a 8 mm section, the 60-500 Hz band and the 10 kHz Nyquist frequency of the default sampling
    assert fluid_core.compactness(2.2e9, 1000.0, 8e-3, 500.0) < 0.02
    assert fluid_core.compactness(2.2e9, 1000.0, 8e-3, 1e4) < 0.4


def test_modes_command_includes_the_fluid(model, capsys):
    from ridgedyn.cli import main

    over = ["--preset", "dynamic", "--set", "geometry.n_ridges=2", "--set", "core.model=fluid",
            "--set", "core.fluid_bulk_modulus=1e4"]
    assert main(["modes", *over, "-n", "3", "--lumped"]) == 0
    out = [float(x) for x in capsys.readouterr().out.split()]
    ref = fluid_core.skin_modes(model, _cfg(**{"core.fluid_bulk_modulus": 1e4}).core, 3, lumped=True)
    np.testing.assert_allclose(out, ref, rtol=1e-5)    # printed with 6 significant digits
    assert main(["modes", *over[:4], "-n", "1", "--lumped"]) == 0
    assert float(capsys.readouterr().out) > 1.3 * out[0]   # the rigid base is stiffer than a soft fluid (1.34x)


def test_fluid_run_file_gives_the_pac_channel(tmp_path):
    """``ridgedyn dynamic`` on the fluid core writes the fluid pressure; ``ridgedyn spectrum --sensor biotac`` reads it."""
    import json

    from ridgedyn.cli import main
    from ridgedyn.results.io import read_netcdf

    run = tmp_path / "run"
    assert main(["dynamic", "--set", "geometry.n_ridges=3", "--set", "core.model=fluid", "--set", "dynamic.duration=4e-3",
                 "--set", "loading.ramp_time=1e-3", "--set", "output.figures=false", "--no-progress",
                 "-o", str(run)]) == 0
    ds = read_netcdf(run / "dynamic.nc")
    assert ds.attrs["core_model"] == "fluid" and "fluid_energy" in ds
    late = ds["time"].values > 3e-3
    assert ds["pressure"].values[late].mean() * ds.attrs["core_area"] == pytest.approx(
        ds["normal_force"].values[late].mean(), rel=0.05)
    out = tmp_path / "spec"
    assert main(["spectrum", str(run / "dynamic.nc"), "--sensor", "biotac", "--set", "output.figures=false",
                 "-o", str(out)]) == 0
    assert any(p.suffix == ".json" for p in out.iterdir())
    assert json.loads(next(p for p in out.iterdir() if p.suffix == ".json").read_text())
