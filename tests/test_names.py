"""Names say what they mean: ridge_period (ridge_width deprecated), one base-sensor name, one sign convention."""
import warnings

import numpy as np
import pytest

from ridgedyn.config import INCH, Config, ConfigError, load_config
from ridgedyn.errors import DeprecatedKeyWarning
from ridgedyn.physics.conventions import NORMAL_SIGN_CONVENTION, TANGENTIAL_SIGN_CONVENTION

ALIASES = [("geometry.ridge_width", "geometry.ridge_period", 5e-4),
           ("dynamic.sensor_x", "dynamic.base_sensor_x", 0.3),
           ("dynamic.sensor_width", "dynamic.base_sensor_width", 2e-3)]


def _get(cfg, dotted):
    sec, _, key = dotted.partition(".")
    return getattr(getattr(cfg, sec), key)


@pytest.mark.parametrize("old, new, value", ALIASES)
def test_deprecated_key_in_set_toml_and_replace_maps_to_the_new_key_and_warns(tmp_path, old, new, value):
    sec, _, key = old.partition(".")
    toml = tmp_path / "c.toml"
    toml.write_text(f"[{sec}]\n{key} = {value!r}\n")
    for make in (lambda: load_config(overrides=[f"{old}={value!r}"]), lambda: load_config(toml),
                 lambda: Config().replace(**{old: value})):
        with pytest.warns(DeprecatedKeyWarning, match=f"{old} is deprecated: use {new}"):
            cfg = make()
        assert _get(cfg, new) == value
        assert cfg == Config().replace(**{new: value})  # same config, same hash
    with pytest.raises(ConfigError, match=f"{old} is the deprecated name of {new}; give only {new}"):
        load_config(overrides={old: value, new: value})


def test_new_key_on_the_command_line_overrides_the_old_name_in_a_file(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("[geometry]\nridge_width = 5e-4\n")
    with pytest.warns(DeprecatedKeyWarning):
        cfg = load_config(toml, overrides=["geometry.ridge_period=4e-4"])
    assert cfg.geometry.ridge_period == 4e-4


def test_current_names_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cfg = load_config(overrides=["geometry.ridge_period=5e-4", "dynamic.base_sensor_x=0.3"])
    assert cfg.geometry.ridge_period == 5e-4 and cfg.geometry.ridge_period == pytest.approx(5e-4)
    assert "ridge_width" not in cfg.to_json() and "sensor_x\"" not in cfg.to_json().replace("base_sensor_x", "")


def test_deprecated_attribute_names_warn_and_read_the_new_field():
    from ridgedyn.fem.geometry import RidgeGeometry

    g = Config().geometry
    with pytest.warns(DeprecatedKeyWarning):
        assert g.ridge_width == g.ridge_period == INCH / 64
    with pytest.warns(DeprecatedKeyWarning):
        assert RidgeGeometry.from_config(g).ridge_width == INCH / 64


def test_cli_names_a_deprecated_key_in_one_warning_line(capsys):
    from ridgedyn.cli import main

    assert main(["config", "show", "--set", "geometry.ridge_width=5e-4"]) == 0
    cap = capsys.readouterr()
    assert cap.err.strip().splitlines() == ["warning: geometry.ridge_width is deprecated: use geometry.ridge_period "
                                            "(same meaning)"]
    assert "ridge_period = 0.0005" in cap.out
    assert main(["config", "show", "--set", "geometry.ridge_width=5e-4", "--set", "geometry.ridge_period=5e-4"]) == 2
    assert "give only geometry.ridge_period" in capsys.readouterr().err


def test_quasistatic_normal_forces_are_compression_positive():
    from quasistatic.results import simulate, to_dataset
    from ridgedyn.fem.model import build_model

    cfg = load_config(overrides={"geometry.n_ridges": 4, "quasistatic.iterations": 5})
    m = build_model(cfg)
    h = simulate(cfg, m)
    ds = to_dataset(h, cfg, m.tip_x)
    assert np.array_equal(ds["tip_fn"].values, -h.fy) and (ds["tip_fn"].values[0] > 0).all()
    assert ds["tip_fn"].attrs["sign_convention"] == NORMAL_SIGN_CONVENTION
    assert ds["tip_ft"].attrs["sign_convention"] == TANGENTIAL_SIGN_CONVENTION
    assert np.allclose(ds["force_ratio"], ds["tip_ft"] / ds["tip_fn"])


def test_dynamic_outputs_share_the_convention_and_name_the_base_sensor():
    from ridgedyn.analysis.signals import from_dataset
    from ridgedyn.solvers.run import run_dynamic

    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, "dynamic.duration": 1e-3,
                                                   "loading.ramp_time": 5e-4, "scan.ramp_time": 5e-4})
    ds = run_dynamic(cfg, progress=False)
    for v in ("normal_force", "contact_fn"):
        assert ds[v].attrs["sign_convention"] == NORMAL_SIGN_CONVENTION and ds[v].attrs["units"] == "N"
        assert ds[v].attrs["long_name"]
    assert ds["normal_force"].values[-1] > 0 and (ds["contact_fn"].values >= 0).all()
    assert "compression positive" in ds["base_sensor_pressure"].attrs["sign_convention"]
    assert ds["base_sensor_pressure"].values[-1] > 0 and ds["pressure"].values[-1] > 0
    assert ds.attrs["base_sensor_width"] == cfg.dynamic.base_sensor_width and ds.attrs["base_sensor_area"] > 0
    assert "base_patch_pressure" not in ds and not any(k.startswith("patch_") for k in ds.attrs)
    # a run file written before the rename is read under either name
    old = ds.rename({"base_sensor_pressure": "base_patch_pressure"})
    assert np.array_equal(from_dataset(old, "base_sensor_pressure").values, ds["base_sensor_pressure"].values)
    with pytest.warns(DeprecatedKeyWarning, match="now called base_sensor_pressure"):
        assert from_dataset(ds, "base_patch_pressure").name == "base_sensor_pressure"
