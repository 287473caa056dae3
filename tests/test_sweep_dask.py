"""A sweep on a Dask cluster: scheduler and two worker processes on 127.0.0.1, started by the test."""
import signal
import sys

import numpy as np
import pytest
import xarray as xr

distributed = pytest.importorskip("distributed", reason="dask[distributed] is not installed")
cloudpickle = pytest.importorskip("cloudpickle", reason="cloudpickle (a dask dependency) is not installed")

from ridgedyn.config import Config  # noqa: E402
from ridgedyn.apps.sweep import run_sweep  # noqa: E402

BASE = Config().replace(**{"friction.mu_kinetic": 0.1, "quasistatic.iterations": 10})
LIMIT_S = 180


def fake_runner(cfg):
    mu = cfg.friction.mu_static
    if mu > 0.45:
        raise RuntimeError(f"deliberate failure at mu_static={mu:g}")
    it = np.arange(cfg.quasistatic.iterations)
    import os
    return (xr.Dataset({"force": ("iteration", mu * cfg.loading.indentation * it)}),
            {"peak_force": float(mu * cfg.loading.indentation * it[-1]), "pid": os.getpid()})


@pytest.fixture
def time_limit():
    def _boom(*_):
        raise TimeoutError(f"Dask sweep test exceeded {LIMIT_S} s")
    old = signal.signal(signal.SIGALRM, _boom)
    signal.alarm(LIMIT_S)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def test_dask_sweep_on_loopback(tmp_path, time_limit):
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers need not import this file
    try:
        with distributed.LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None, protocol="tcp") as cluster:
            address = cluster.scheduler_address
            assert address.startswith("tcp://127.0.0.1:")
            params = ["friction.mu_static=0.2,0.3,0.4,0.5", "loading.indentation=1e-6,2e-6"]
            res = run_sweep(BASE, params, fake_runner, tmp_path / "d", scheduler=address, progress=False)
            assert (res.total, res.done, res.failed) == (8, 6, 2)
            ref = run_sweep(BASE, params, fake_runner, tmp_path / "s", workers=1, progress=False)
            again = run_sweep(BASE, params, fake_runner, tmp_path / "d", scheduler=address, progress=False)
            assert (again.done, again.skipped, again.failed) == (0, 6, 2)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    a = xr.open_dataset(res.path, engine="h5netcdf").load()
    b = xr.open_dataset(ref.path, engine="h5netcdf").load()
    for v in ["force", "peak_force", "status", "error", "config_hash"]:
        xr.testing.assert_identical(a[v], b[v])
    pids = {int(p) for p in a["pid"].values.ravel() if np.isfinite(p)}
    assert len(pids) >= 1 and all(p != __import__("os").getpid() for p in pids)  # ran in the workers


def test_unreachable_scheduler_is_a_usage_error(time_limit):
    from ridgedyn.errors import UsageError
    from ridgedyn.apps.sweep.executors import DaskExecutor

    with pytest.raises(UsageError, match="--scheduler"):
        DaskExecutor("tcp://127.0.0.1:9", timeout=2)
