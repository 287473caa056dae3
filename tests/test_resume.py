"""Interrupt-and-resume equality for a short dynamic run (issue 6).

Written against the dynamic solver's announced API,
``ridgedyn.solvers.run.run_dynamic(cfg, checkpoint_path=..., resume=...) -> xarray.Dataset``:
a run in a subprocess is interrupted with SIGINT once its first checkpoint exists; resuming from that
checkpoint must give the same numbers, bit for bit, as an uninterrupted run. Skipped (with the reason)
while that API is not there yet.
"""
import inspect
import signal
import subprocess
import sys

import numpy as np
import pytest

from ridgedyn.config import load_config

dynamics = pytest.importorskip("ridgedyn.solvers.run", reason="ridgedyn.solvers.run (dynamic solver) not written yet")

# 80 samples in 8 jitted chunks of 10: checkpoints (every 1 ms of wall time) between chunks
OVERRIDES = {"geometry.n_ridges": 3, "dynamic.duration": 4e-3, "dynamic.chunk_samples": 10,
             "output.checkpoint_interval": 1e-3}


def _require_api():
    fn = getattr(dynamics, "run_dynamic", None)
    if fn is None:
        pytest.skip("ridgedyn.solvers.run.run_dynamic does not exist yet")
    params = inspect.signature(fn).parameters
    if not {"checkpoint_path", "resume"} <= set(params):
        pytest.skip("run_dynamic has no checkpoint_path/resume arguments yet")
    return fn


def _assert_bitwise_equal(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.variables:
        x, y = np.asarray(a[name].values), np.asarray(b[name].values)
        assert x.shape == y.shape, name
        if x.dtype.kind in "fc":
            assert np.array_equal(x, y, equal_nan=True), f"{name} differs after resume"
        else:
            assert np.array_equal(x, y), f"{name} differs after resume"


def test_interrupted_then_resumed_equals_uninterrupted(tmp_path, interrupt_once):
    run_dynamic = _require_api()
    cfg = load_config(preset="dynamic", overrides=OVERRIDES)
    ckpt = tmp_path / "run.ckpt"
    partial = tmp_path / "partial.nc"
    code = ("import sys; from ridgedyn.config import load_config; from ridgedyn.results.io import write_netcdf\n"
            "from ridgedyn.solvers.run import run_dynamic, RunInterrupted\n"
            f"cfg = load_config(preset='dynamic', overrides={OVERRIDES!r})\n"
            "try:\n"
            f"    run_dynamic(cfg, checkpoint_path={str(ckpt)!r}, progress=False)\n"
            "except RunInterrupted as exc:\n"
            f"    write_netcdf(exc.dataset, {str(partial)!r}, cfg)\n"
            "    sys.exit(130)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    rc, err = interrupt_once(proc, ckpt.exists, signal.SIGINT)
    if rc == 0:
        pytest.skip("the run finished before it could be interrupted; lengthen dynamic.duration")
    assert rc in (130, -signal.SIGINT), err
    assert ckpt.exists(), "no checkpoint after SIGINT"
    resumed = run_dynamic(cfg, checkpoint_path=ckpt, resume=True, progress=False)
    full = run_dynamic(cfg, progress=False)
    _assert_bitwise_equal(resumed, full)
    # the results flushed at the interrupt are a readable prefix of the full run
    from ridgedyn.results.io import read_netcdf
    part = read_netcdf(partial)
    n = part.sizes["time"]
    assert 0 < n <= full.sizes["time"]
    _assert_bitwise_equal(part.drop_vars([v for v in part.variables if "field_time" in part[v].dims]),
                          full.isel(time=slice(0, n)).drop_vars(
                              [v for v in full.variables if "field_time" in full[v].dims]))


def test_same_config_same_numbers():
    run_dynamic = _require_api()
    cfg = load_config(preset="dynamic", overrides={**OVERRIDES, "dynamic.duration": 5e-4})
    _assert_bitwise_equal(run_dynamic(cfg, progress=False), run_dynamic(cfg, progress=False))
