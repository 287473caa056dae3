"""``ridgedyn dynamic``: outputs, exit status 2 on bad input, SIGTERM -> 143 with a readable partial file, --resume."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ridgedyn.cli import main
from ridgedyn.config import load_config
from ridgedyn.solvers.run import build_setup
from ridgedyn.results.io import read_netcdf

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SMALL = ["--set", "geometry.n_ridges=3", "--no-progress"]


def test_cli_writes_dataset_summary_and_figures(tmp_path, capsys):
    rc = main(["dynamic", *SMALL, "--set", "dynamic.duration=2e-3", "--set", "loading.ramp_time=1e-3",
               "-o", str(tmp_path)])
    assert rc == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if "steps/s" in ln][0]
    phases = json.loads((tmp_path / "summary.json").read_text())["stick_phase_steps"]
    # a run with no stick phase had printed "phases of nan steps"
    assert "nan" not in line and (("no stick phase" in line) if phases is None else (f"phases of {phases:.3g}" in line))
    for f in ("dynamic.nc", "summary.json", "forces.png", "contact_states.png", "energies.png"):
        assert (tmp_path / f).is_file(), f
    s = json.loads((tmp_path / "summary.json").read_text())
    for k in ("mean_normal_force", "stick_fraction", "slip_events", "energy_balance_error", "dt", "steps"):
        assert k in s
    ds = read_netcdf(tmp_path / "dynamic.nc")
    from ridgedyn.cli.commands.dynamic import DEFAULT_PRESET
    su = build_setup(load_config(preset=DEFAULT_PRESET, overrides={"geometry.n_ridges": 3}))
    assert ds.sizes["time"] == 40 and ds.sizes["contact"] == su.contact_dofs.shape[0]
    assert "config_hash" in ds.attrs
    assert not (tmp_path / "dynamic.ckpt.npz").exists()


def test_cli_refuses_unstable_dt(tmp_path, capsys):
    rc = main(["dynamic", *SMALL, "--set", "dynamic.solver=explicit", "--set", "dynamic.dt=1e-3", "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "dynamic.dt" in err and len(err.strip().splitlines()) == 1


def test_cli_refuses_the_explicit_step_with_the_modal_solver(tmp_path, capsys):
    """The modal solver (the default) has its own step: an explicit ``dynamic.dt`` is refused, not ignored."""
    rc = main(["dynamic", *SMALL, "--set", "dynamic.dt=1e-6", "-o", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("config error: dynamic.dt must be 0 with dynamic.solver = 'modal'")
    assert "dynamic.modal_dt" in err and len(err.splitlines()) == 1
    rc = main(["dynamic", *SMALL, "--set", "dynamic.driver=diffrax", "-o", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("config error: dynamic.driver must be 'scan' with dynamic.solver = 'modal'")


def test_cli_warnings_are_one_line_without_source_paths(tmp_path, capsys):
    # an under-sampled grating warns while the set-up is built; the too-large dt then stops the run at once
    rc = main(["dynamic", *SMALL, "--set", "dynamic.solver=explicit", "--set", "surface.kind=sine",
               "--set", "surface.wavelength=1e-4", "--set", "dynamic.dt=1e-3", "-o", str(tmp_path)])
    lines = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(lines) == 2
    assert lines[0].startswith("warning: the surface's shortest wavelength") and ".py" not in lines[0]
    assert lines[1].startswith("config error: dynamic.dt")


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("dynamic_*.toml")))
def test_examples_are_valid(name):
    cfg = load_config(EXAMPLES / name, preset="dynamic", overrides={"geometry.n_ridges": 3})
    su = build_setup(cfg)
    assert su.n_samples > 0 and su.dt <= su.dt_stable


def test_sigterm_flushes_partial_then_resume_is_bit_identical(tmp_path):
    """SIGTERM after chunk 4 of 12 (raised by the run loop's testing hook, so it always lands mid-run):
    exit 143, a readable partial file of exactly 40 samples, and ``--resume`` finishes bit-identical."""
    import os

    from ridgedyn.solvers.run import TEST_SIGNAL_ENV

    args = ["dynamic", "--set", "geometry.n_ridges=3", "--set", "dynamic.duration=6e-3",
            "--set", "dynamic.chunk_samples=10", "--set", "output.checkpoint_interval=1e3",
            "--set", "output.figures=false", "--no-progress"]
    out = tmp_path / "run"
    env = dict(os.environ, **{TEST_SIGNAL_ENV: "4:SIGTERM"})
    proc = subprocess.run([sys.executable, "-m", "ridgedyn", *args, "-o", str(out)],
                          stderr=subprocess.PIPE, text=True, env=env, timeout=300)
    assert proc.returncode == 143, proc.stderr
    assert (out / "dynamic.ckpt.npz").exists()
    part = read_netcdf(out / "dynamic.nc")
    assert part.attrs["complete"] == 0 and part.sizes["time"] == 40
    assert main([*args, "--resume", "-o", str(out)]) == 0
    ref = tmp_path / "ref"
    assert main([*args, "-o", str(ref)]) == 0
    a, b = read_netcdf(out / "dynamic.nc"), read_netcdf(ref / "dynamic.nc")
    assert a.attrs["complete"] == 1 and a.sizes["time"] == 120
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values), v
