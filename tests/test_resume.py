"""Interrupt-and-resume equality for a short dynamic run.

A run in a subprocess is interrupted with SIGINT right after its third chunk, by the run loop's
testing hook (``ridgedyn.solvers.run.TEST_SIGNAL_ENV``: the process raises the signal itself, so
the interrupt always lands mid-run and the test never depends on timing). Resuming from the
checkpoint written at the interrupt must give the same numbers, bit for bit, as an uninterrupted
run, and the results flushed at the interrupt must be exactly the first three chunks of it.
"""
import os
import signal
import subprocess
import sys

import numpy as np

from ridgedyn.config import load_config
from ridgedyn.results.io import read_netcdf
from ridgedyn.solvers.run import TEST_SIGNAL_ENV, run_dynamic

# 80 samples in 8 jitted chunks of 10; the hook interrupts after chunk 3 (30 samples)
OVERRIDES = {"geometry.n_ridges": 3, "dynamic.duration": 4e-3, "dynamic.chunk_samples": 10,
             "output.checkpoint_interval": 1e3}
STOP_AFTER = 3


def _assert_bitwise_equal(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.variables:
        x, y = np.asarray(a[name].values), np.asarray(b[name].values)
        assert x.shape == y.shape, name
        if x.dtype.kind in "fc":
            assert np.array_equal(x, y, equal_nan=True), f"{name} differs after resume"
        else:
            assert np.array_equal(x, y), f"{name} differs after resume"


def test_interrupted_then_resumed_equals_uninterrupted(tmp_path):
    cfg = load_config(preset="dynamic", overrides=OVERRIDES)
    ckpt = tmp_path / "run.ckpt"
    partial = tmp_path / "partial.nc"
    code = ("import sys; from ridgedyn.config import load_config; from ridgedyn.results.io import write_netcdf\n"
            "import ridgedyn; ridgedyn.enable_x64()\n"      # as a Python user must (the CLI does it for its own runs)
            "from ridgedyn.solvers.run import run_dynamic, RunInterrupted\n"
            f"cfg = load_config(preset='dynamic', overrides={OVERRIDES!r})\n"
            "try:\n"
            f"    run_dynamic(cfg, checkpoint_path={str(ckpt)!r}, progress=False)\n"
            "except RunInterrupted as exc:\n"
            f"    write_netcdf(exc.dataset, {str(partial)!r}, cfg)\n"
            "    sys.exit(130)\n")
    env = dict(os.environ, **{TEST_SIGNAL_ENV: f"{STOP_AFTER}:SIGINT"})
    proc = subprocess.run([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True, env=env, timeout=300)
    assert proc.returncode == 130, proc.stderr
    # the checkpoint interval (1000 s) is never reached: this checkpoint is the one written at the signal
    assert ckpt.exists(), "no checkpoint after SIGINT"
    resumed = run_dynamic(cfg, checkpoint_path=ckpt, resume=True, progress=False)
    full = run_dynamic(cfg, progress=False)
    _assert_bitwise_equal(resumed, full)
    # the results flushed at the interrupt are exactly the first STOP_AFTER chunks of the full run
    part = read_netcdf(partial)
    assert part.attrs["complete"] == 0
    assert part.sizes["time"] == STOP_AFTER * OVERRIDES["dynamic.chunk_samples"] < full.sizes["time"]
    n = part.sizes["time"]
    _assert_bitwise_equal(part.drop_vars([v for v in part.variables if "field_time" in part[v].dims]),
                          full.isel(time=slice(0, n)).drop_vars(
                              [v for v in full.variables if "field_time" in full[v].dims]))


def test_the_testing_hook_is_inert_when_unset(monkeypatch):
    """Without the variable a run is never interrupted (and the hook parses ``k`` and ``k:SIGNAME``)."""
    from ridgedyn.solvers import run as run_mod

    monkeypatch.delenv(TEST_SIGNAL_ENV, raising=False)
    assert run_mod._test_signal_hook() is None
    monkeypatch.setenv(TEST_SIGNAL_ENV, "2")
    assert run_mod._test_signal_hook() == (2, int(signal.SIGINT))
    monkeypatch.setenv(TEST_SIGNAL_ENV, "5:SIGTERM")
    assert run_mod._test_signal_hook() == (5, int(signal.SIGTERM))


def test_same_config_same_numbers():
    cfg = load_config(preset="dynamic", overrides={**OVERRIDES, "dynamic.duration": 5e-4})
    _assert_bitwise_equal(run_dynamic(cfg, progress=False), run_dynamic(cfg, progress=False))


def test_same_config_same_numbers_without_a_mode_cache():
    # the modes computed afresh for each run (seeded Lanczos start): the same bits, as with the cache
    cfg = load_config(preset="dynamic", overrides={**OVERRIDES, "dynamic.duration": 5e-4, "dynamic.modal_cache": False})
    _assert_bitwise_equal(run_dynamic(cfg, progress=False), run_dynamic(cfg, progress=False))
