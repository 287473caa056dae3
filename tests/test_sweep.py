"""Parameter sweeps with a cheap fake runner: grid, failing point, resume (also after a kill), executors, CLI."""
import contextlib
import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from ridgedyn.cli import main
from ridgedyn.config import Config, ConfigError, from_dict
from ridgedyn.apps.sweep import (RUNNERS, build_points, combine_points, parse_param, point_path, register_runner,
                            run_sweep)

HERE = Path(__file__).resolve().parent
BASE = Config().replace(**{"friction.mu_kinetic": 0.1})
FAIL_ABOVE = 0.45  # the fake runner fails for mu_static above this


def fake_runner(cfg):
    """A 'run' whose result is known in closed form: force(i) = mu * indentation * i over n iterations."""
    mu, d, n = cfg.friction.mu_static, cfg.loading.indentation, cfg.quasistatic.iterations
    if mu > FAIL_ABOVE:
        raise RuntimeError(f"deliberate failure at mu_static={mu:g}")
    it = np.arange(n)
    ds = xr.Dataset({"force": (("iteration",), mu * d * it, {"units": "N"})}, coords={"iteration": it})
    log = os.environ.get("RIDGEDYN_TEST_SWEEP_LOG")
    if log:
        with open(log, "a") as fh:
            fh.write(cfg.hash() + "\n")
    return ds, {"peak_force": float(mu * d * (n - 1)), "iterations": n, "note": "text metrics are kept in JSON"}


def killer_runner(cfg):
    """Behaves like fake_runner, but the whole process dies (SIGKILL) at mu_static = 0.3."""
    if abs(cfg.friction.mu_static - 0.3) < 1e-12:
        os.kill(os.getpid(), signal.SIGKILL)
    return fake_runner(cfg)


PARAMS = ["friction.mu_static=0.2:0.5:4", "loading.indentation=1e-6,3e-6"]


def _expected_peak(mu, d, n=200):
    return mu * d * (n - 1)


def test_parse_param_ranges_and_lists():
    assert parse_param("friction.mu_static=0.1:0.5:5") == ("friction.mu_static", [0.1, 0.2, 0.30000000000000004, 0.4, 0.5]) \
        or np.allclose(parse_param("friction.mu_static=0.1:0.5:5")[1], [0.1, 0.2, 0.3, 0.4, 0.5])
    assert parse_param("loading.indentation=1e-6, 2e-6") == ("loading.indentation", [1e-6, 2e-6])
    assert parse_param("surface.kind=flat,sine") == ("surface.kind", ["flat", "sine"])
    assert parse_param("geometry.n_ridges=5") == ("geometry.n_ridges", [5])
    for bad in ["friction.mu_static", "friction.nope=1", "nosection.x=1", "friction.mu_static=1:2",
                "friction.mu_static=1:2:0", "friction.mu_static=a:b:3", "friction.mu_static=1,,2",
                "friction.mu_static=nan:1:3", "friction.mu_static="]:
        with pytest.raises(ConfigError, match="--param"):
            parse_param(bad)
    import warnings

    with warnings.catch_warnings():   # ends whose distance overflows: refused, without numpy's overflow warning
        warnings.simplefilter("error")
        with pytest.raises(ConfigError, match="a finite distance apart"):
            parse_param("friction.mu_static=-1.7e308:1.7e308:3")


def test_points_are_validated_before_anything_runs(tmp_path):
    with pytest.raises(ConfigError, match="friction.mu_static"):
        run_sweep(BASE, ["friction.mu_static=-1,0.3"], fake_runner, tmp_path / "o", workers=1, progress=False)
    with pytest.raises(ConfigError, match="geometry.n_ridges"):  # 3:4:3 gives 3.5, not an integer
        build_points(BASE, [parse_param("geometry.n_ridges=3:4:3")])
    with pytest.raises(ConfigError, match="same length"):
        build_points(BASE, [parse_param("friction.mu_static=0.2,0.3"), parse_param("loading.indentation=1e-6")],
                     zip=True)
    with pytest.raises(ConfigError, match="repeated"):
        build_points(BASE, [parse_param("friction.mu_static=0.2,0.2")])
    assert not (tmp_path / "o").exists()


def test_factorial_sweep_with_a_failing_point(tmp_path):
    out = tmp_path / "s"
    res = run_sweep(BASE, PARAMS, fake_runner, out, workers=1, progress=False)
    assert (res.total, res.done, res.skipped, res.failed) == (8, 6, 0, 2)
    ds = xr.open_dataset(res.path, engine="h5netcdf").load()
    assert ds["peak_force"].dims == ("friction.mu_static", "loading.indentation")
    assert ds["force"].dims == ("friction.mu_static", "loading.indentation", "iteration")
    mus, ds_ = ds["friction.mu_static"].values, ds["loading.indentation"].values
    np.testing.assert_allclose(mus, [0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(ds_, [1e-6, 3e-6])
    for i, mu in enumerate(mus):
        for j, d in enumerate(ds_):
            failed = mu > FAIL_ABOVE
            assert int(ds["status"][i, j]) == int(failed)
            if failed:
                assert "deliberate failure at mu_static=0.5" in str(ds["error"].values[i, j])
                assert np.isnan(ds["peak_force"][i, j]) and np.all(np.isnan(ds["force"][i, j]))
            else:
                assert str(ds["error"].values[i, j]) == ""
                assert float(ds["peak_force"][i, j]) == pytest.approx(_expected_peak(mu, d), rel=1e-14)
                np.testing.assert_allclose(ds["force"][i, j], mu * d * np.arange(200), rtol=1e-14)
    assert ds.attrs["n_failed"] == 2 and json.loads(ds.attrs["summary_metrics"]) == ["peak_force", "iterations"]
    assert (out / "sweep.png").is_file()
    # each finished point carries its full resolved configuration
    for p in build_points(BASE, [parse_param(s) for s in PARAMS]):
        f = point_path(out, p.hash)
        if p.values["friction.mu_static"] > FAIL_ABOVE:
            assert not f.exists() and (out / "points" / f"{p.hash}.error.json").is_file()
            continue
        one = xr.open_dataset(f, engine="h5netcdf")
        assert from_dict(json.loads(one.attrs["config"])) == p.config
        assert one.attrs["config_hash"] == p.hash
        one.close()


def test_rerun_resumes_and_retries_failures(tmp_path, monkeypatch):
    out = tmp_path / "s"
    log = tmp_path / "calls.log"
    monkeypatch.setenv("RIDGEDYN_TEST_SWEEP_LOG", str(log))
    first = run_sweep(BASE, PARAMS, fake_runner, out, workers=1, progress=False)
    assert len(log.read_text().split()) == 6
    before = xr.open_dataset(first.path, engine="h5netcdf").load()
    log.unlink()
    second = run_sweep(BASE, PARAMS, fake_runner, out, workers=1, progress=False)
    assert (second.done, second.skipped, second.failed) == (0, 6, 2)
    assert not log.exists()  # no finished point ran again
    after = xr.open_dataset(second.path, engine="h5netcdf").load()
    for v in ["force", "peak_force", "status", "error", "config_hash"]:
        xr.testing.assert_identical(before[v], after[v])
    # widen the grid: only the new points run
    third = run_sweep(BASE, ["friction.mu_static=0.2:0.5:4", "loading.indentation=1e-6,3e-6,5e-6"], fake_runner,
                      out, workers=1, progress=False)
    assert (third.done, third.skipped, third.failed) == (3, 6, 3)


def test_unreadable_point_file_is_run_again(tmp_path):
    out = tmp_path / "s"
    run_sweep(BASE, ["friction.mu_static=0.2,0.3"], fake_runner, out, workers=1, progress=False)
    p = build_points(BASE, [parse_param("friction.mu_static=0.2,0.3")])[1]
    point_path(out, p.hash).write_bytes(b"half a file")
    res = run_sweep(BASE, ["friction.mu_static=0.2,0.3"], fake_runner, out, workers=1, progress=False)
    assert (res.done, res.skipped) == (1, 1)


def test_killed_sweep_resumes(tmp_path):
    """SIGKILL in the middle of a sweep: finished points survive, a re-run completes the rest."""
    out = tmp_path / "s"
    code = ("from ridgedyn.apps.sweep import run_sweep; from ridgedyn.config import Config; "
            f"run_sweep(Config().replace(**{{'friction.mu_kinetic': 0.1}}), {PARAMS!r}, 'test_sweep:killer_runner', "
            f"{str(out)!r}, workers=1, progress=False)")
    env = dict(os.environ, PYTHONPATH=f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    finished = sorted(p.name for p in (out / "points").glob("*.nc"))
    assert len(finished) == 2  # grid order: mu=0.2 at both indentations, then the kill at mu=0.3
    assert not (out / "sweep.nc").exists()
    res = run_sweep(BASE, PARAMS, fake_runner, out, workers=1, progress=False)
    assert (res.done, res.skipped, res.failed) == (4, 2, 2)
    ds = xr.open_dataset(res.path, engine="h5netcdf").load()
    assert int((ds["status"] == 0).sum()) == 6


def test_zip_sweep(tmp_path):
    res = run_sweep(BASE, ["friction.mu_static=0.2,0.3,0.4", "quasistatic.iterations=3,5,7"], fake_runner,
                    tmp_path, zip=True, workers=1, progress=False)
    ds = xr.open_dataset(res.path, engine="h5netcdf").load()
    assert ds["peak_force"].dims == ("point",) and ds.sizes["point"] == 3
    np.testing.assert_array_equal(ds["quasistatic.iterations"].values, [3, 5, 7])
    np.testing.assert_allclose(ds["peak_force"], [0.2 * 2e-6 * 2, 0.3 * 2e-6 * 4, 0.4 * 2e-6 * 6], rtol=1e-14)
    # shorter runs are padded with NaN along their own dimension
    assert ds.sizes["iteration"] == 7 and np.isnan(ds["force"][0, 3:]).all() and not np.isnan(ds["force"][2]).any()


def test_process_pool_matches_serial(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))  # spawned workers import this module by name
    serial = run_sweep(BASE, PARAMS, fake_runner, tmp_path / "a", workers=1, progress=False)
    pooled = run_sweep(BASE, PARAMS, "test_sweep:fake_runner", tmp_path / "b", workers=2, progress=False)
    assert (pooled.done, pooled.failed) == (serial.done, serial.failed) == (6, 2)
    a = xr.open_dataset(serial.path, engine="h5netcdf").load()
    b = xr.open_dataset(pooled.path, engine="h5netcdf").load()
    for v in ["force", "peak_force", "status", "error", "config_hash"]:
        xr.testing.assert_identical(a[v], b[v])


def test_registry_mode_and_cli_exit_status(tmp_path, monkeypatch):
    monkeypatch.setitem(RUNNERS, "fake", "test_sweep:fake_runner")
    monkeypatch.syspath_prepend(str(HERE))
    err = io.StringIO()
    argv = ["sweep", "--set", "friction.mu_kinetic=0.1", "--mode", "fake", "--workers", "1", "--no-progress",
            "-o", str(tmp_path / "c")]
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(argv + ["--param", "friction.mu_static=0.2,0.5"])
    assert rc == 1 and "1 of 2 sweep points failed" in err.getvalue()
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        assert main(argv + ["--param", "friction.mu_static=0.2,0.3"]) == 0
    for bad, field in [(["--param", "friction.mu_static=0.2,abc"], "friction.mu_static"),
                       (["--param", "friction.bogus=1"], "friction.bogus"),
                       ([], "--param"),
                       (["--param", "friction.mu_static=0.2", "--workers", "0"], "--workers")]:
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            rc = main(argv + bad)
        lines = err.getvalue().strip().splitlines()
        assert rc == 2 and len(lines) == 1 and field in lines[0], (bad, lines)
    with pytest.raises(ConfigError, match="--mode"):
        run_sweep(BASE, ["friction.mu_static=0.2"], "no_such_mode", tmp_path / "d", workers=1)
    register_runner("fake2", "test_sweep:fake_runner")
    try:
        assert run_sweep(BASE, ["friction.mu_static=0.2"], "fake2", tmp_path / "e", workers=1,
                         progress=False).done == 1
    finally:
        RUNNERS.pop("fake2")


def test_combine_marks_points_that_never_ran(tmp_path):
    points = build_points(BASE, [parse_param("friction.mu_static=0.2,0.3")])
    ds = combine_points(tmp_path, points, ["friction.mu_static"])
    assert list(ds["status"].values) == [1, 1] and "interrupted" in str(ds["error"].values[0])


#: The point at which :func:`interrupting_runner` interrupts the sweep (index 4 of mu_static = 0.2:0.4:12).
INTERRUPT_AT = 0.2 + 4 * 0.2 / 11


def interrupting_runner(cfg):
    """A point of 1 s (2 s from INTERRUPT_AT on); the one at INTERRUPT_AT first sends SIGINT to the sweep
    (its worker's parent).

    The interrupt is triggered by the sweep's own progress, never by a timer outside it: with 2 workers
    taking points in order, the point at index 4 starts only after its worker has finished earlier
    points, so at least one point is kept; the 8 points from there on take 8 s more on 2 workers, so a
    sweep that ignored the interrupt would finish them all, whatever the load of the machine.
    """
    import time
    if abs(cfg.friction.mu_static - INTERRUPT_AT) < 1e-9:
        os.kill(os.getppid(), signal.SIGINT)
    time.sleep(2.0 if cfg.friction.mu_static > INTERRUPT_AT - 1e-9 else 1.0)
    return fake_runner(cfg)


def test_sigint_stops_a_parallel_sweep_and_keeps_finished_points(tmp_path):
    out = tmp_path / "s"
    env = dict(os.environ, PYTHONPATH=f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    cmd = [sys.executable, "-m", "ridgedyn", "sweep", "--set", "friction.mu_kinetic=0.1", "--no-progress",
           "--param", "friction.mu_static=0.2:0.4:12", "--mode", "test_sweep:interrupting_runner", "--workers", "2",
           "-o", str(out)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 130 and "Traceback" not in proc.stderr, proc.stderr
    n_kept = len(list((out / "points").glob("*.nc")))
    assert 1 <= n_kept < 12
    res = run_sweep(BASE, ["friction.mu_static=0.2:0.4:12"], fake_runner, out, workers=1, progress=False)
    assert (res.skipped, res.done, res.failed) == (n_kept, 12 - n_kept, 0)


def unsavable_runner(cfg):
    ds, summary = fake_runner(cfg)
    if cfg.friction.mu_static > 0.25:
        ds.attrs["nested"] = {"not": "netCDF"}
    return ds, summary


def test_result_that_cannot_be_saved_fails_only_its_point(tmp_path):
    res = run_sweep(BASE, ["friction.mu_static=0.2,0.3"], unsavable_runner, tmp_path, workers=1, progress=False)
    assert (res.done, res.failed) == (1, 1)
    assert "could not be saved as netCDF" in next(iter(res.errors.values()))


def test_unknown_metric_falls_back_with_a_warning(tmp_path, capsys):
    res = run_sweep(BASE, ["friction.mu_static=0.2,0.3"], fake_runner, tmp_path, workers=1, progress=False,
                    metric="nope")
    assert res.figure is not None and "--metric 'nope'" in capsys.readouterr().err
