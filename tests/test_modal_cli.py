"""The modal solver through the run loop and the CLI: same outputs as the explicit solver, checkpoint/resume, SIGINT."""
import json
import signal
import subprocess
import sys

import numpy as np
import pytest

from ridgedyn.cli import main
from ridgedyn.results.io import read_netcdf

SMALL = ["--set", "geometry.n_ridges=3", "--no-progress", "--set", "dynamic.duration=3e-3",
         "--set", "loading.ramp_time=1e-3"]


pytestmark = pytest.mark.usefixtures("modal_cache")


def test_cli_modal_run_writes_the_explicit_solvers_outputs(tmp_path):
    out_m, out_e = tmp_path / "modal", tmp_path / "explicit"
    assert main(["dynamic", *SMALL, "--set", "dynamic.solver=modal", "-o", str(out_m)]) == 0
    assert main(["dynamic", *SMALL, "--set", "dynamic.solver=explicit", "-o", str(out_e)]) == 0
    for f in ("dynamic.nc", "summary.json", "forces.png", "contact_states.png", "energies.png"):
        assert (out_m / f).is_file(), f
    m, e = read_netcdf(out_m / "dynamic.nc"), read_netcdf(out_e / "dynamic.nc")
    assert set(e.data_vars) <= set(m.data_vars)
    assert set(m.data_vars) - set(e.data_vars) == {"solver_residual", "solver_iterations", "solver_factorizations"}
    for v in e.data_vars:
        assert m[v].dims == e[v].dims and m[v].shape == e[v].shape, v
    assert m.attrs["solver"] == "modal" and e.attrs["solver"] == "explicit" and m.attrs["n_modes"] > 0
    s = json.loads((out_m / "summary.json").read_text())
    assert s["energy_balance_error"] < 1e-9 and s["complete"]
    # the second run of the same mesh reads its modes from the cache
    assert main(["dynamic", *SMALL, "--set", "dynamic.solver=modal", "-o", str(tmp_path / "again")]) == 0
    assert read_netcdf(tmp_path / "again" / "dynamic.nc").attrs["modal_cache_hit"] == 1
    np.testing.assert_array_equal(read_netcdf(tmp_path / "again" / "dynamic.nc")["normal_force"].values,
                                  m["normal_force"].values)


def test_cli_modal_refuses_a_step_above_the_sample_period(tmp_path, capsys):
    rc = main(["dynamic", *SMALL, "--set", "dynamic.solver=modal", "--set", "dynamic.modal_dt=1e-3", "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "dynamic.modal_dt" in err and len(err.strip().splitlines()) == 1


OVERRIDES = {"geometry.n_ridges": 3, "dynamic.duration": 6e-3, "dynamic.chunk_samples": 10,
             "output.checkpoint_interval": 1e-3, "dynamic.solver": "modal"}


def test_modal_run_interrupted_then_resumed_equals_uninterrupted(tmp_path):
    import os

    from ridgedyn.config import load_config
    from ridgedyn.solvers.run import TEST_SIGNAL_ENV, run_dynamic

    cfg = load_config(preset="dynamic", overrides=OVERRIDES)
    run_dynamic(cfg, progress=False)               # fills the mode cache, so the child starts fast
    ckpt = tmp_path / "run.ckpt"
    code = ("import sys; from ridgedyn.config import load_config\n"
            "import ridgedyn; ridgedyn.enable_x64()\n"
            "from ridgedyn.solvers.run import run_dynamic, RunInterrupted\n"
            f"cfg = load_config(preset='dynamic', overrides={OVERRIDES!r})\n"
            "try:\n"
            f"    run_dynamic(cfg, checkpoint_path={str(ckpt)!r}, progress=False)\n"
            "except RunInterrupted:\n"
            "    sys.exit(130)\n")
    env = dict(os.environ, **{TEST_SIGNAL_ENV: "2:SIGINT"})   # the run signals itself after chunk 2 (of 12)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode in (130, -signal.SIGINT), proc.stderr
    assert ckpt.exists()
    resumed = run_dynamic(cfg, checkpoint_path=ckpt, resume=True, progress=False)
    full = run_dynamic(cfg, progress=False)
    assert set(resumed.data_vars) == set(full.data_vars)
    for name in full.data_vars:
        assert np.array_equal(resumed[name].values, full[name].values), name
