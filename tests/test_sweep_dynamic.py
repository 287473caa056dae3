"""End to end: a tiny dynamic sweep with the real solver; each point equals a direct run bit for bit."""
import numpy as np
import pytest
import xarray as xr

from ridgedyn.config import load_config
from ridgedyn.apps.sweep import load_point, run_sweep

dynamics = pytest.importorskip("ridgedyn.solvers.run", reason="dynamic solver not written yet")


def test_tiny_dynamic_sweep(tmp_path):
    base = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 1e-3,
                                                     "friction.mu_kinetic": 0.1})
    res = run_sweep(base, ["friction.mu_static=0.2,0.4"], "dynamic", tmp_path, workers=1, progress=False)
    assert (res.done, res.failed) == (2, 0)
    ds = xr.open_dataset(res.path, engine="h5netcdf").load()
    assert ds["normal_force"].dims == ("friction.mu_static", "time")
    assert ds["contact_state"].dtype.kind == "i"
    cfg = base.replace(**{"friction.mu_static": 0.4})
    direct = dynamics.run_dynamic(cfg, progress=False)
    one = load_point(tmp_path, cfg.hash())
    for v in ("normal_force", "friction_force", "contact_state"):
        np.testing.assert_array_equal(one[v].values, direct[v].values)
        np.testing.assert_array_equal(ds[v].sel({"friction.mu_static": 0.4}).values, direct[v].values)
    summary = dynamics.summarize(direct)
    assert float(ds["mean_normal_force"].sel({"friction.mu_static": 0.4})) == summary["mean_normal_force"]


def test_batched_dynamic_sweep_equals_unbatched(tmp_path):
    """--batch (jax.vmap over points of equal shape) gives the same points as running them one by one."""
    base = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 1e-3,
                                                     "friction.mu_kinetic": 0.1})
    params = ["friction.mu_static=0.2,0.4", "loading.indentation=1e-6,2e-6"]
    a = run_sweep(base, params, "dynamic", tmp_path / "serial", workers=1, progress=False)
    b = run_sweep(base, params, "dynamic", tmp_path / "batch", batch=True, progress=False)
    assert (b.done, b.failed) == (4, 0)
    da = xr.open_dataset(a.path, engine="h5netcdf").load()
    db = xr.open_dataset(b.path, engine="h5netcdf").load()
    for v in ("normal_force", "friction_force", "pressure", "mean_normal_force"):
        # sums over mirror-symmetric contact nodes cancel to round-off early in the ramp, and vmap may
        # order them differently: the absolute floor scales with the variable
        np.testing.assert_allclose(db[v].values, da[v].values, rtol=1e-9, atol=1e-9 * np.abs(da["normal_force"].values).max())
    np.testing.assert_array_equal(db["contact_state"].values, da["contact_state"].values)
    # a re-run resumes: nothing left to do
    assert run_sweep(base, params, "dynamic", tmp_path / "batch", batch=True, progress=False).skipped == 4


def test_batch_needs_dynamic_mode(tmp_path):
    from ridgedyn.config import ConfigError
    with pytest.raises(ConfigError, match="--batch"):
        run_sweep(load_config(), ["friction.mu_static=0.2,0.3"], "quasistatic", tmp_path, batch=True, progress=False)
