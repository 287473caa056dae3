"""End to end: a tiny quasi-static sweep through the CLI with the real solver."""
import contextlib
import io

import numpy as np
import xarray as xr

import quasistatic
from ridgedyn.cli import main


def test_tiny_quasistatic_sweep_runs_and_resumes(tmp_path):
    argv = ["sweep", "--set", "quasistatic.iterations=20", "--set", "mesh.tip_refinement=0",
            "--set", "geometry.n_ridges=5", "--set", "friction.mu_kinetic=0.1",
            "--param", "friction.mu_static=0.2,0.4", "--param", "loading.indentation=1e-6,2e-6",
            "--mode", "quasistatic", "--workers", "1", "--no-progress", "-o", str(tmp_path)]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    assert "4 points: 4 run, 0 already finished" in out.getvalue()
    ds = xr.open_dataset(tmp_path / "sweep.nc", engine="h5netcdf").load()
    assert ds["status"].values.tolist() == [[0, 0], [0, 0]]
    metric = __import__("json").loads(ds.attrs["summary_metrics"])[0]
    assert ds[metric].dims == ("friction.mu_static", "loading.indentation")
    assert np.isfinite(ds[metric].values).any()  # a metric may be NaN where it is undefined (no slip yet)
    # each point equals a direct solver call with the same configuration
    from ridgedyn.config import load_config
    cfg = load_config(overrides=["quasistatic.iterations=20", "mesh.tip_refinement=0", "geometry.n_ridges=5",
                                 "friction.mu_kinetic=0.1", "friction.mu_static=0.4", "loading.indentation=2e-6"])
    direct = quasistatic.summary(quasistatic.run(cfg))
    key = metric if metric in direct else metric.removeprefix("summary_")
    got = float(ds[metric].sel({"friction.mu_static": 0.4, "loading.indentation": 2e-6}))
    want = float("nan") if direct[key] is None else float(direct[key])
    assert got == want or (np.isnan(got) and np.isnan(want))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    assert "4 points: 0 run, 4 already finished" in out.getvalue()
