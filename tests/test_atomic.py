"""Atomic writes: a failure or a crash during a write never leaves a half-written file under the final name;
an unwritable folder or a full disk is reported as OutputError (exit 2), before a run where detectable."""
import contextlib
import errno
import io
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from ridgedyn.cli import main
from ridgedyn.config import Config
from ridgedyn.errors import OutputError
from ridgedyn.files import atomic_write, ensure_output_dir, write_json
from ridgedyn.results.io import read_netcdf, write_netcdf


def _leftovers(d: Path):
    return sorted(p.name for p in d.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("exc", [ValueError("bad value"), KeyboardInterrupt()])
def test_failed_write_keeps_the_old_file(tmp_path, exc):
    target = tmp_path / "out.txt"
    target.write_text("old, complete")

    def writer(p):
        p.write_text("new, half")
        raise exc

    with pytest.raises(type(exc)):
        atomic_write(target, writer)
    assert target.read_text() == "old, complete"
    assert _leftovers(tmp_path) == []


def test_disk_full_during_write_is_an_output_error(tmp_path):
    target = tmp_path / "out.nc"

    def writer(p):
        p.write_bytes(b"\x00" * 100)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(OutputError, match="No space left on device") as info:
        atomic_write(target, writer)
    assert str(target) in str(info.value)
    assert not target.exists() and _leftovers(tmp_path) == []


def test_sigkill_during_write_leaves_no_file_under_the_final_name(tmp_path):
    target = tmp_path / "run.nc"
    code = ("import os, signal; from ridgedyn.results.io import atomic_write\n"
            "def w(p):\n"
            "    with open(p, 'wb') as fh:\n"
            "        fh.write(b'x' * 65536); fh.flush(); os.fsync(fh.fileno())\n"
            "        os.kill(os.getpid(), signal.SIGKILL)\n"
            f"atomic_write({str(target)!r}, w)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not target.exists()
    assert len(_leftovers(tmp_path)) == 1  # the hidden temporary, never mistaken for a result


def test_netcdf_round_trip_records_provenance(tmp_path):
    cfg = Config().replace(**{"friction.mu_static": 0.3})
    ds = xr.Dataset({"f": ("t", np.arange(4.0))})
    path = write_netcdf(ds, tmp_path / "r.nc", cfg, seed=7)
    back = read_netcdf(path)
    np.testing.assert_array_equal(back["f"], ds["f"])
    assert back.attrs["config_hash"] == cfg.hash() and back.attrs["seed"] == "7"
    assert _leftovers(tmp_path) == []


def test_unwritable_output_is_reported_before_the_run(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(OutputError, match="not writable"):
        ensure_output_dir(blocker / "sub")
    with pytest.raises(OutputError, match="could not write"):
        write_json(blocker / "x.json", {"a": 1})
    err = io.StringIO()
    with contextlib.redirect_stderr(err):  # the sweep stops before running anything: exit 2, one line
        rc = main(["sweep", "--param", "friction.mu_static=0.2,0.3", "--set", "friction.mu_kinetic=0.1",
                   "--mode", "no.such.module:run", "-o", str(blocker / "sweep"), "--no-progress"])
    lines = err.getvalue().strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "not writable" in lines[0]


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores directory permissions")
def test_read_only_folder_is_reported(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="not writable"):
            ensure_output_dir(d)
    finally:
        d.chmod(0o700)


def test_full_disk_is_reported_before_a_sweep(tmp_path, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(10 << 20, 10 << 20, 1 << 10))
    with pytest.raises(OutputError, match="MiB free"):
        ensure_output_dir(tmp_path, min_free_bytes=1 << 20)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["sweep", "--param", "friction.mu_static=0.2,0.3", "--set", "friction.mu_kinetic=0.1",
                   "--mode", "no.such.module:run", "-o", str(tmp_path / "s"), "--no-progress"])
    assert rc == 2 and "MiB free" in err.getvalue() and not (tmp_path / "s" / "sweep.nc").exists()
