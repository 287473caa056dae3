"""Selective mass scaling (ridgedyn.solvers.explicit.mass_scaling): element bound, target step, what it leaves alone."""
import numpy as np
import pytest

from ridgedyn.config import ConfigError, load_config
from ridgedyn.solvers.run import build_setup
from ridgedyn.fem.assembly import max_angular_frequency, natural_frequencies
from ridgedyn.solvers.explicit.mass_scaling import assemble_lumped, element_frequencies, element_lumped_masses, scale_to_time_step
from ridgedyn.fem.model import build_model

SMALL = {"geometry.n_ridges": 4, "dynamic.solver": "explicit"}  # mass scaling raises the explicit step


@pytest.fixture(scope="module")
def thesis_model():
    """The thesis mesh (refined tips: its smallest elements set a 0.6 us undamped step)."""
    return build_model(load_config(preset="thesis", overrides=SMALL))


def test_element_masses_assemble_to_the_hrz_lumped_mass(thesis_model):
    fe = thesis_model.fe
    me = element_lumped_masses(fe)
    assert me.shape == (fe.basis.nelems, 12) and (me > 0).all()
    np.testing.assert_allclose(assemble_lumped(fe, np.ones(fe.basis.nelems), me), fe.M_lumped,
                               rtol=1e-12, atol=1e-14 * fe.M_lumped.max())


def test_element_frequencies_bound_the_global_one_and_scale_as_one_over_sqrt_density(thesis_model):
    fe, free = thesis_model.fe, thesis_model.free
    we = element_frequencies(fe)
    w = max_angular_frequency(fe.K, fe.M_lumped, free)
    assert w <= we.max() * (1 + 1e-8)          # Irons' element eigenvalue theorem
    assert w >= 0.5 * we.max()                 # and not a vacuous bound
    # uniform density x4 halves every frequency
    w4 = max_angular_frequency(fe.K, assemble_lumped(fe, np.full(fe.basis.nelems, 4.0)), free)
    assert w4 == pytest.approx(w / 2, rel=1e-6)
    # the largest element frequencies sit in the smallest (tip-refined) elements
    p, t = fe.mesh.p, fe.mesh.t
    e1, e2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
    h = np.sqrt(0.5 * np.abs(e1[0] * e2[1] - e1[1] * e2[0]))  # sqrt of the triangle area, m
    top = we > np.quantile(we, 0.95)
    assert h[top].max() < np.median(h)


@pytest.mark.parametrize("target", [0.8e-6, 1.0e-6, 1.5e-6])
def test_scaling_reaches_the_target_step_and_scales_only_the_limiting_elements(thesis_model, target):
    fe, free = thesis_model.fe, thesis_model.free
    dt0 = 2 / max_angular_frequency(fe.K, fe.M_lumped, free)
    assert dt0 < target
    r = scale_to_time_step(fe, free, target)
    # the global (Lanczos) undamped step meets the target, and the threshold search is tight
    assert target <= r.dt_stable_undamped <= 1.01 * target
    assert 2 / max_angular_frequency(fe.K, r.m, free) == pytest.approx(r.dt_stable_undamped, rel=1e-6)
    assert (r.factors >= 1).all() and 0 < r.n_scaled < fe.basis.nelems
    # scaled elements are exactly the ones with the highest element frequency
    we = element_frequencies(fe)
    assert we[r.factors > 1].min() >= we[r.factors == 1].max()
    # added mass reported consistently with the mass vector
    assert r.m.sum() / fe.M_lumped.sum() - 1 == pytest.approx(r.added_mass_fraction, rel=1e-9)
    assert 0 < r.added_mass_fraction < 0.2


def test_no_scaling_when_the_mesh_already_meets_the_target(thesis_model):
    fe, free = thesis_model.fe, thesis_model.free
    r = scale_to_time_step(fe, free, 0.1e-6)
    assert r.n_scaled == 0 and r.added_mass_fraction == 0 and (r.m == fe.M_lumped).all()
    with pytest.raises(ValueError, match="dt_target"):
        scale_to_time_step(fe, free, 0.0)


@pytest.mark.parametrize("target, tol", [(0.8e-6, 0.005), (1.0e-6, 0.025)])
def test_low_modes_drop_as_the_kinetic_energy_share_of_the_added_mass_predicts(thesis_model, target, tol):
    """Adding mass lowers every eigenfrequency (min-max); with ``e_k = phi_k^T dM phi_k`` (the share of
    mode k's kinetic energy that sits in the added mass) the Rayleigh quotient of the unchanged mode
    gives ``f_k' ~ f_k / sqrt(1 + e_k)``, an upper bound for the lowest mode. The scaled tip elements
    are at the top of the slab, where the low modes move most, so ``e_k`` exceeds the added mass
    fraction (measured: 1.2 % mass -> e 1-8 %, modes -0.6 to -4 %)."""
    fe, free = thesis_model.fe, thesis_model.free
    r = scale_to_time_step(fe, free, target)
    f0, phi = natural_frequencies(fe.K, fe.M_lumped, free, n=8, return_modes=True)
    f1 = natural_frequencies(fe.K, r.m, free, n=8)
    e = np.einsum("ik,i,ik->k", phi, r.m - fe.M_lumped, phi)
    pred = f0 / np.sqrt(1 + e)
    assert (f1 <= f0 * (1 + 1e-9)).all()
    assert f1[0] <= pred[0] * (1 + 1e-9)
    np.testing.assert_allclose(f1, pred, rtol=tol)
    assert (e > 0).all() and (1 - f1 / f0).max() > 0.1 * r.added_mass_fraction   # the shift is real


def test_dynamic_setup_applies_and_reports_it(thesis_model):
    base = {**SMALL, "dynamic.duration": 1e-3}
    plain = build_setup(load_config(preset="thesis", overrides=base), thesis_model)
    scaled = build_setup(load_config(preset="thesis", overrides={**base, "dynamic.mass_scaling_dt": 1e-6}),
                         thesis_model)
    assert plain.mass_scaling is None
    assert scaled.mass_scaling.n_scaled > 0
    assert scaled.dt_stable > 2 * plain.dt_stable      # damped limits: 0.2 us -> > 0.4 us
    assert 2 / scaled.omega_max >= 1e-6
    np.testing.assert_allclose(np.asarray(scaled.system.m), scaled.mass_scaling.m)
    with pytest.raises(ConfigError, match=r"dynamic\.mass_scaling_dt"):
        load_config(preset="thesis", overrides={"dynamic.mass_scaling_dt": -1e-6})


def test_cli_refuses_a_target_that_would_make_the_skin_another_body(tmp_path, capsys):
    from ridgedyn.cli import main

    rc = main(["dynamic", "--preset", "thesis", "--set", "geometry.n_ridges=4", "--set", "dynamic.solver=explicit",
               "--set", "dynamic.mass_scaling_dt=3e-6",
               "--set", "dynamic.duration=1e-3", "--no-progress", "-o", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0].startswith("config error: dynamic.mass_scaling_dt = 3e-06 s would add") and "up to 25%" in err[0]


def test_cli_run_with_mass_scaling_reports_it(tmp_path, capsys):
    import json

    from ridgedyn.cli import main

    out = tmp_path / "o"
    rc = main(["dynamic", "--preset", "thesis", "--set", "geometry.n_ridges=4", "--set", "dynamic.solver=explicit",
               "--set", "dynamic.mass_scaling_dt=0.8e-6",
               "--set", "dynamic.duration=2e-3", "--set", "output.figures=false", "--no-progress", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 0 and "selective mass scaling: 128 elements" in err
    s = json.loads((out / "summary.json").read_text())
    assert 0.005 < s["added_mass_fraction"] < 0.02 and s["dt_stable"] > 0.25e-6
