"""CLI: ``ridgedyn quasistatic`` outputs, and bad input -> exit 2 naming the field."""
import json

import numpy as np
import pytest

from ridgedyn.cli import main
from ridgedyn.results.io import read_netcdf

SMALL = ["--set", "geometry.n_ridges=4", "--set", "mesh.tip_refinement=0", "--set", "quasistatic.iterations=40"]


@pytest.mark.parametrize("setting, field", [
    ("friction.mu_static=0", "friction.mu_static"),
    ("friction.mu_static=-0.1", "friction.mu_static"),
    ("quasistatic.step=0", "quasistatic.step"),
    ("quasistatic.step=-1e-7", "quasistatic.step"),
    ("quasistatic.iterations=1", "quasistatic.iterations"),
    ("quasistatic.reverse_at_iteration=400", "quasistatic.reverse_at_iteration"),
    ("quasistatic.reverse_at_iteration=1", "quasistatic.reverse_at_iteration"),
    ("loading.curvature=spherical", "loading.curvature"),
    ("quasistatic.backend=dense", "quasistatic.backend"),
])
def test_bad_input_exits_2_naming_the_field(tmp_path, capsys, setting, field):
    rc = main(["quasistatic", "--set", setting, "-o", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert field in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_bad_curvature_radius_and_flat_profile_exit_2(tmp_path, capsys):
    rc = main(["quasistatic", *SMALL, "--set", "loading.curvature=thesis", "--set", "loading.curvature_radius=1e-4",
               "-o", str(tmp_path)])
    assert rc == 2 and "loading.curvature_radius" in capsys.readouterr().err
    rc = main(["quasistatic", *SMALL, "--set", "geometry.ridge_profile=flat", "-o", str(tmp_path)])
    assert rc == 2 and "geometry.ridge_profile" in capsys.readouterr().err


def test_quasistatic_command_writes_dataset_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["quasistatic", *SMALL, "-o", str(out)]) == 0
    assert "slip wavelength" in capsys.readouterr().out
    ds = read_netcdf(out / "quasistatic.nc")
    assert set(ds.dims) == {"iteration", "ridge"} and ds.sizes["iteration"] == 40 and ds.sizes["ridge"] == 4
    for v in ("surface_displacement", "tip_u", "tip_v", "tip_ft", "tip_fn", "force_ratio", "slipped"):
        assert v in ds
    assert "config_hash" in ds.attrs and "ridgedyn_version" in ds.attrs
    assert np.allclose(ds["force_ratio"], ds["tip_ft"] / ds["tip_fn"])
    assert "compression positive" in ds["tip_fn"].attrs["sign_convention"]
    s = json.loads((out / "summary.json").read_text())
    for k in ("slip_wavelength", "slip_wavelength_spread", "cascade_wavelength", "transition_distance",
              "sum_normal_force_initial", "iterations"):
        assert k in s
    assert s["iterations"] == 40 and s["sum_normal_force_initial"] > 0  # compression positive
    for name in ("tip_displacement", "force_ratio", "normal_force", "sum_normal_force"):
        assert (out / f"{name}.png").stat().st_size > 1000


def test_run_api_honours_coulomb_and_event_method():
    import quasistatic as qs
    from ridgedyn.config import Config

    cfg = Config().replace(**{"geometry.n_ridges": 4, "mesh.tip_refinement": 0, "friction.law": "coulomb",
                              "friction.mu_kinetic": 0.12, "quasistatic.method": "event", "quasistatic.iterations": 20})
    ds = qs.run(cfg)
    sl = ds["slipped"].values.astype(bool)
    assert sl.any() and np.allclose(np.abs(ds["force_ratio"].values[sl]), 0.12)
    assert qs.summary(ds)["method"] == "event"


def test_a_wavelength_set_by_the_step_warns(tmp_path):
    """A 1 mm step reported a slip wavelength of 2000 um (two steps) as a result; the default's 5 steps are quiet."""
    import warnings

    import quasistatic as qs
    from ridgedyn.config import load_config

    base = {"geometry.n_ridges": 4, "mesh.tip_refinement": 0, "quasistatic.iterations": 40}
    with pytest.warns(qs.StepQuantizationWarning, match=r"spans 2 steps of quasistatic\.step = 0\.001 m"):
        s = qs.summary(qs.run(load_config(overrides={**base, "quasistatic.step": 1e-3})))
    assert s["slip_wavelength_steps"] == pytest.approx(2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", qs.StepQuantizationWarning)
        s = qs.summary(qs.run(load_config(overrides=base)))
        assert s["slip_wavelength_steps"] > 2.5
        assert qs.summary(qs.run(load_config(overrides={**base, "quasistatic.method": "event"})))[
            "slip_wavelength_steps"] is None


def test_a_contact_spring_softer_than_the_tips_warns():
    """A kstiff near the tips' own stiffness takes up part of the indentation: at 1e5 N/m the thesis mesh's initial
    normal force is 13 % low and its slip wavelength 1.6 um instead of 2.0 um, and nothing said so. The warning
    names the bound; the thesis's 1e10 N/m and an exact constraint are quiet."""
    import warnings

    import quasistatic as qs
    from ridgedyn.config import load_config
    from ridgedyn.fem.model import build_model

    base = {"geometry.n_ridges": 4, "mesh.tip_refinement": 0, "quasistatic.iterations": 10}
    cfg = load_config(overrides=base)
    model = build_model(cfg)
    stiff = qs.tip_system(cfg, model)
    tip_k = float(np.abs(np.diag(stiff.S)).max())
    assert stiff.spring_share == pytest.approx(tip_k / 1e10)
    with warnings.catch_warnings():
        warnings.simplefilter("error", qs.SoftSpringWarning)
        fn_stiff = qs.run(cfg, model)["tip_fn"].values[0].sum()
        exact = qs.run(cfg.replace(**{"quasistatic.tip_load": "constraint",
                                      "quasistatic.spring_stiffness": 1.0}), model)["tip_fn"].values[0].sum()
        # just inside the bound: 1 % of the tips' compliance is quiet
        qs.run(cfg.replace(**{"quasistatic.spring_stiffness": 1.01 * tip_k / qs.results.SOFT_SPRING_SHARE}), model)
    assert fn_stiff == pytest.approx(exact, rel=1e-5)
    soft = cfg.replace(**{"quasistatic.spring_stiffness": 5 * tip_k})
    with pytest.warns(qs.SoftSpringWarning, match=r"quasistatic\.spring_stiffness = .* N/m is within 5x .*set it above "
                                                     r".* N/m or use quasistatic\.tip_load = 'constraint'"):
        fn_soft = qs.run(soft, model)["tip_fn"].values[0].sum()
    assert fn_soft < 0.95 * exact  # what the warning is about: the indentation is not imposed
