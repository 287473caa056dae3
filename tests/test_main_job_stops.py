"""The main job's dynamic stage when it stops early: a failure names its cause on one line (exit 1, its samples
kept, no spectrum), and an interrupt keeps its samples and checkpoint so that ``--resume`` finishes the run."""
import os
import subprocess
import sys

import numpy as np

from ridgedyn.cli import main
from ridgedyn.results.io import read_netcdf

#: the main job's dynamic stage only, short (the section's fluid core in force control)
SHORT = ["--skip", "mesh", "--skip", "quasistatic", "--set", "spectrum.start_time=0", "--no-progress"]


def test_a_failed_dynamic_stage_exits_1_with_one_line_and_its_samples(tmp_path, capsys, modal_cache):
    """27x the section's load pushes a node outside the contact reach into the surface at 0.7 ms. The main job had
    ended in a traceback, with nothing written although the message said the results were kept."""
    out = tmp_path / "r"
    # every candidate in the solve from the start: the section's own slots (65 of them) would grow twice under this
    # load, compiling the chunk three times for a test of the failure
    rc = main(["run", "-o", str(out), *SHORT, "--set", "loading.normal_force=2", "--set", "dynamic.duration=0.004",
               "--set", "dynamic.modal_contact_slots=1"])
    err = capsys.readouterr().err
    assert rc == 1 and "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "[1/2] dynamic: numerical failure detected" in lines[0] and "modal_reach" in lines[0]
    ds = read_netcdf(out / "dynamic" / "dynamic.nc")
    assert ds.attrs["complete"] == 0 and 0 < ds.sizes["time"] < 80
    assert not (out / "spectrum").exists()


def test_an_interrupted_main_job_resumes_bit_identical(tmp_path, modal_cache):
    """SIGTERM after chunk 2 of 6: exit 143, the 20 samples so far in dynamic/dynamic.nc, the checkpoint kept, and
    ``ridgedyn run --resume`` ends as a run that was never stopped. The interrupted main job had written no samples
    and had no way to continue. ``--resume`` with no checkpoint is refused before any stage runs."""
    from ridgedyn.solvers.run import TEST_SIGNAL_ENV

    args = ["run", *SHORT, "--skip", "spectrum", "--set", "dynamic.duration=3e-3", "--set", "dynamic.chunk_samples=10",
            "--set", "output.checkpoint_interval=1e3", "--set", "output.figures=false"]
    out = tmp_path / "run"
    env = dict(os.environ, **{TEST_SIGNAL_ENV: "2:SIGTERM"})
    proc = subprocess.run([sys.executable, "-m", "ridgedyn", *args, "-o", str(out)],
                          stderr=subprocess.PIPE, text=True, env=env, timeout=300)
    assert proc.returncode == 143, proc.stderr
    assert "continue with the same command and --resume" in proc.stderr
    assert (out / "dynamic" / "dynamic.ckpt.npz").exists()
    part = read_netcdf(out / "dynamic" / "dynamic.nc")
    assert part.attrs["complete"] == 0 and part.sizes["time"] == 20
    assert main([*args, "--resume", "-o", str(out)]) == 0
    assert not (out / "dynamic" / "dynamic.ckpt.npz").exists()
    ref = tmp_path / "ref"
    assert main([*args, "-o", str(ref)]) == 0
    a, b = read_netcdf(out / "dynamic" / "dynamic.nc"), read_netcdf(ref / "dynamic" / "dynamic.nc")
    assert a.attrs["complete"] == 1 and a.sizes["time"] == 60
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values), v
    assert main([*args, "--resume", "-o", str(tmp_path / "none")]) == 2
    assert not (tmp_path / "none").exists()
