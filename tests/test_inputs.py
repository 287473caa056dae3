"""Inputs: measured profiles, the one CSV reader, explicit presets, file modes, sweeps' blow-up rule,
no global state changed on import, and the study scripts' cache key."""
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from cli_capture import run_cli as _run
from ridgedyn.cli import main
from ridgedyn.config import ConfigError, SurfaceConfig, load_config
from ridgedyn.errors import UsageError
from ridgedyn.files import provenance, read_csv, write_json
from ridgedyn.physics.preflight import ProfileLengthWarning, preflight
from ridgedyn.physics.surfaces import ProfileFillWarning, from_file, make_surface

ROOT = Path(__file__).resolve().parents[1]


def _profile(tmp_path, rows, name="prof.csv", header="x,z"):
    p = tmp_path / name
    p.write_text((header + "\n" if header else "") + "\n".join(rows) + "\n")
    return p


def _rows(n=101, span=0.02, amp=1e-6):
    x = np.linspace(0, span, n)
    return [f"{float(a)!r},{float(b)!r}" for a, b in zip(x, amp * np.sin(2 * np.pi * x / 1e-3))]


# ------------------------------------------------------------------ measured profiles


@pytest.mark.parametrize("bad,shown", [("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("", "an empty cell")])
def test_nan_row_refused_naming_file_line_and_value(tmp_path, bad, shown):
    rows = _rows()
    rows[10] = "0.002," + bad
    p = _profile(tmp_path, rows)
    with pytest.raises(ConfigError) as exc:
        from_file(p)
    msg = str(exc.value)
    assert str(p) in msg and "line 12" in msg and shown in msg and "surface.fill" in msg and "\n" not in msg


def test_nan_row_refused_by_the_dynamic_command_with_exit_2(tmp_path):
    rows = _rows()
    rows[3] = "0.0006,nan"
    p = _profile(tmp_path, rows)
    rc, out, err = _run(["dynamic", "--set", "surface.kind=file", "--set", f"surface.file={json.dumps(str(p))}",
                         "--set", "geometry.n_ridges=3", "-o", str(tmp_path / "o"), "--no-progress"])
    assert rc == 2 and "line 5" in err and str(p) in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_fill_interpolate_fills_and_warns_with_the_count(tmp_path):
    x = np.linspace(0, 0.02, 101)
    z = 1e-6 * np.sin(2 * np.pi * x / 1e-3)
    rows = [f"{float(a)!r},{float(b)!r}" for a, b in zip(x, z)]
    for i in (10, 11, 40):
        rows[i] = f"{float(x[i])!r},nan"
    p = _profile(tmp_path, rows)
    with pytest.warns(ProfileFillWarning, match="filled 3 missing height"):
        s = from_file(p, fill="interpolate")
    keep = np.ones(x.size, bool)
    keep[[10, 11, 40]] = False
    np.testing.assert_allclose(s.height_np(x), np.interp(x, x[keep], z[keep]), atol=1e-15)
    with pytest.warns(ProfileFillWarning):
        make_surface(SurfaceConfig(kind="file", file=str(p), fill="interpolate"))
    all_nan = _profile(tmp_path, ["0,nan", "1e-3,nan"], name="allnan.csv")
    with pytest.raises(ConfigError, match="line 2"):
        from_file(all_nan, fill="interpolate")


@pytest.mark.parametrize("rows,line", [(["0,0", "1e-3,0", "1e-3,1e-6", "2e-3,0"], "line 4"),
                                       (["0,0", "2e-3,0", "1e-3,1e-6"], "line 4")])
def test_non_increasing_or_duplicate_x_refused(tmp_path, rows, line):
    with pytest.raises(ConfigError, match=f"x must increase.*{line}") as err:
        from_file(_profile(tmp_path, rows))
    assert "np." not in str(err.value)  # plain numbers ("x = 0.001 after 0.002"), not numpy reprs


@pytest.mark.parametrize("scale,what", [(1e6, "um"), (1e3, "mm")])
def test_profile_not_in_metres_refused(tmp_path, scale, what):
    x = np.linspace(0, 0.02, 51)
    z = 5e-6 * np.sin(2 * np.pi * x / 2e-3)
    p = _profile(tmp_path, [f"{float(a * scale)!r},{float(b * scale)!r}" for a, b in zip(x, z)])
    with pytest.raises(ConfigError, match="read in metres"):
        from_file(p)


def test_nan_x_and_too_fine_spacing_refused(tmp_path):
    with pytest.raises(ConfigError, match="line 3 has x = nan"):
        from_file(_profile(tmp_path, ["0,0", "nan,0", "1e-3,0"]))
    with pytest.raises(ConfigError, match="table points"):
        from_file(_profile(tmp_path, ["0,0", "1e-15,0", "0.5,0"], name="fine.csv"))


def test_profile_shorter_than_the_scan_travel_warns_what_happens(tmp_path):
    # x in [-1, 1.5] mm; the 3-ridge skin spans [0, 1.19] mm and the surface moves by +1.86 mm in 0.1 s,
    # so the skin passes over [-1.86, 1.19] mm of it
    x = np.linspace(-1e-3, 1.5e-3, 51)
    p = _profile(tmp_path, [f"{float(a)!r},{float(1e-6 * np.sin(2 * np.pi * a / 1e-3))!r}" for a in x])
    cfg = load_config(preset="dynamic", overrides={"surface.kind": "file", "surface.file": str(p),
                                                    "geometry.n_ridges": 3, "dynamic.duration": 0.1})
    with pytest.warns(ProfileLengthWarning, match="held at the end values"):
        preflight(cfg, ["dynamic"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", ProfileLengthWarning)
        preflight(cfg.replace(**{"dynamic.duration": 0.02}), ["dynamic"])  # 0.26 mm of scan: covered


def test_one_csv_reader_for_surfaces_and_signals(tmp_path):
    from ridgedyn.analysis import signals
    from ridgedyn.physics import surfaces

    for mod in (signals, surfaces):
        src = Path(mod.__file__).read_text()
        assert "read_csv" in src and "genfromtxt" not in src and "loadtxt" not in src
    p = tmp_path / "sig.csv"
    t = np.arange(64) / 1000.0
    p.write_text("# recorded\ntime (s),pressure (Pa)\n" + "\n".join(f"{float(a)!r};{float(b)!r}" for a, b in zip(t, np.sin(t))) + "\n")
    tab = read_csv(p, 2, UsageError, "x")
    assert tab.data.shape == (64, 2) and tab.lines[0] == 3 and tab.header == ("time (s)", "pressure (Pa)")
    sig = signals.load_csv(p)
    assert sig.unit == "Pa" and sig.fs == pytest.approx(1000.0)
    p.write_text("time,value\n" + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(t, np.sin(t))) + "\n0.064,nan\n")
    with pytest.raises(UsageError, match="line 66 has value nan"):
        signals.load_csv(p)


def test_a_csv_of_several_signals_is_read_by_column_name(tmp_path):
    """``--signal normal_force`` of a time,pressure,normal_force file had been the pressure column, labelled
    normal_force; a name the header lacks, or a header-less file of three columns, is now refused."""
    from ridgedyn.analysis import signals

    t = np.arange(64) / 1000.0
    rows = "\n".join(f"{float(a)!r},{float(np.sin(a))!r},{float(np.cos(a))!r}" for a in t) + "\n"
    p = tmp_path / "three.csv"
    p.write_text("time (s),pressure (Pa),normal_force (N)\n" + rows)
    sig = signals.load_csv(p, name="normal_force")
    np.testing.assert_array_equal(sig.values, np.cos(t))
    assert sig.unit == "N" and sig.name == "normal_force"
    np.testing.assert_array_equal(signals.load_csv(p, name="pressure").values, np.sin(t))
    with pytest.raises(UsageError, match=r"has no column 'friction_force'; its value columns are pressure, "
                                         r"normal_force \(choose one with --signal\)"):
        signals.load_csv(p, name="friction_force")
    p.write_text(rows)
    with pytest.raises(UsageError, match="has 3 columns and no header naming them"):
        signals.load_csv(p, name="pressure")
    p.write_text("time,x\n" + "\n".join(f"{float(a)!r},{float(np.sin(a))!r}" for a in t) + "\n")    # one value column: read
    np.testing.assert_array_equal(signals.load_csv(p, name="pressure").values, np.sin(t))


# ------------------------------------------------------------------ presets


def _captured_dynamic_configs(monkeypatch, tmp_path, argv_dynamic, argv_sweep):
    """The Config the ``dynamic`` command and ``sweep --mode dynamic`` would run (nothing is solved)."""
    import ridgedyn.apps.sweep as sweep_mod
    import ridgedyn.cli.commands.dynamic as dyn_cmd
    import ridgedyn.solvers.run as run_mod

    seen = {}

    class Stop(Exception):
        pass

    def fake_build_setup(cfg, model=None, **kw):   # kw: progress
        seen["dynamic"] = cfg
        raise Stop

    def fake_run_sweep(cfg, *a, **k):
        seen["sweep"] = cfg
        raise Stop

    monkeypatch.setattr(run_mod, "build_setup", fake_build_setup)
    monkeypatch.setattr(run_mod, "build_any_setup", fake_build_setup)
    monkeypatch.setattr(sweep_mod, "run_sweep", fake_run_sweep)
    for argv in (argv_dynamic, argv_sweep):
        with pytest.raises(Stop):
            main(argv)
    assert dyn_cmd is not None
    return seen["dynamic"], seen["sweep"]


@pytest.mark.parametrize("toml_head,cli,expect", [
    ("", [], "dynamic"),                                    # no preset named: the dynamic runs' default
    ('preset = "dynamic_sharp"\n', [], "dynamic_sharp"),    # the file names its preset
    ('preset = "dynamic_sharp"\n', ["--preset", "converged"], "converged"),  # --preset overrides it
])
def test_one_toml_gives_the_same_config_through_dynamic_and_sweep(monkeypatch, tmp_path, toml_head, cli, expect):
    p = tmp_path / "c.toml"
    p.write_text(toml_head + "[geometry]\nn_ridges = 3\n[dynamic]\nduration = 1e-3\n")
    a, b = _captured_dynamic_configs(
        monkeypatch, tmp_path, ["dynamic", str(p), *cli, "-o", str(tmp_path / "d"), "--no-progress"],
        ["sweep", str(p), *cli, "--mode", "dynamic", "--param", "friction.mu_static=0.2,0.3", "-o", str(tmp_path / "s")])
    assert a == b and a.hash() == b.hash() and a.preset == b.preset == expect
    assert a == load_config(p, preset=cli[1] if cli else None, default_preset="dynamic")


def test_preset_key_in_toml_and_its_provenance(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('preset = "converged"\n[geometry]\nn_ridges = 3\n')
    cfg = load_config(p)
    assert cfg.preset == "converged" and cfg.geometry.ridge_profile == "rounded"
    assert provenance(cfg)["preset"] == "converged" and provenance(load_config())["preset"] == "none"
    assert cfg.replace(**{"friction.mu_static": 0.3}).preset == "converged"
    rc, out, err = _run(["config", "show", str(p)])
    assert rc == 0 and 'preset = "converged"' in out
    back = tmp_path / "back.toml"
    back.write_text(out.partition("\n")[2])
    assert load_config(back) == cfg and load_config(back).preset == "converged"
    rc, out, err = _run(["mesh", str(p), "-o", str(tmp_path / "m")])
    assert rc == 0
    assert json.loads((tmp_path / "m" / "mesh.json").read_text())["provenance"]["preset"] == "converged"
    p.write_text('preset = "nosuch"\n')
    rc, out, err = _run(["config", "show", str(p)])
    assert rc == 2 and "preset (top-level key" in err and "nosuch" in err


def test_config_show_mode_dynamic_resolves_as_a_dynamic_run():
    rc, out, err = _run(["config", "show", "--mode", "dynamic", "--hash"])
    assert rc == 0 and out.strip() == load_config(preset="dynamic").hash()


# ------------------------------------------------------------------ sweeps: a blow-up is a failed point


@pytest.mark.parametrize("batch", [True, False])
def test_blown_up_sweep_point_is_failed_and_retried(monkeypatch, tmp_path, batch):
    import ridgedyn.solvers.run as run_mod
    from ridgedyn.apps.sweep import run_sweep

    real = run_mod.build_setup

    def unstable_for_mu_03(cfg, model=None):  # the point mu_static = 0.3 runs 5 % above the stable step
        su = real(cfg, model)
        return su.with_system(dt=1.05 * 2.0 / su.omega_max) if cfg.friction.mu_static == 0.3 else su

    monkeypatch.setattr(run_mod, "build_setup", unstable_for_mu_03)
    base = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 2e-3, "dynamic.solver": "explicit",
                                                     "dynamic.damping_ratio": 0.0, "friction.mu_kinetic": 0.1})
    kw = dict(batch=True) if batch else dict(workers=1)
    res = run_sweep(base, ["friction.mu_static=0.2,0.3"], "dynamic", tmp_path, progress=False, **kw)
    assert (res.done, res.failed) == (1, 1)
    [msg] = res.errors.values()
    assert msg.startswith("NumericalBlowUp: numerical blow-up detected at step")
    ds = xr.open_dataset(res.path, engine="h5netcdf").load()
    assert int(ds["status"].sel({"friction.mu_static": 0.3})) == 1
    again = run_sweep(base, ["friction.mu_static=0.2,0.3"], "dynamic", tmp_path, progress=False, **kw)
    assert (again.skipped, again.failed) == (1, 1)  # the failed point is retried, the finished one kept


# ------------------------------------------------------------------ files honour the umask


@pytest.mark.parametrize("mask,mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_written_files_honour_the_umask(tmp_path, mask, mode):
    from ridgedyn.results.io import write_netcdf

    old = os.umask(mask)
    try:
        a = write_json(tmp_path / "a.json", {"x": 1})
        b = write_netcdf(xr.Dataset({"v": ("t", np.arange(3.0))}), tmp_path / "b.nc")
    finally:
        os.umask(old)
    assert (a.stat().st_mode & 0o777) == mode and (b.stat().st_mode & 0o777) == mode


# ------------------------------------------------------------------ no global state changed on import

_IMPORT_ALL = r"""
import importlib, pkgutil, sys
import jax, matplotlib
before = (jax.config.jax_enable_x64, dict.__getitem__(matplotlib.rcParams, "backend"))
import ridgedyn, quasistatic
names = []
for pkg in (ridgedyn, quasistatic):
    for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        if m.name.endswith("__main__"):
            continue
        importlib.import_module(m.name)
        names.append(m.name)
after = (jax.config.jax_enable_x64, dict.__getitem__(matplotlib.rcParams, "backend"))
assert len(names) > 40, names
print(before == after, before, after)
"""


def test_importing_every_module_changes_no_global_state():
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "JAX_ENABLE_X64")}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run([sys.executable, "-c", _IMPORT_ALL], capture_output=True, text=True, env=env,
                          timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("True"), proc.stdout


def test_dynamics_without_x64_refuses_with_a_clear_message():
    code = ("import ridgedyn\nfrom ridgedyn.solvers.run import build_setup\n"
            "try:\n    build_setup(ridgedyn.load_config(overrides={'geometry.n_ridges': 2}))\n"
            "except RuntimeError as e:\n    print('refused:', e)\n"
            "ridgedyn.enable_x64()\nimport jax\nprint(jax.config.jax_enable_x64)\n")
    env = {k: v for k, v in os.environ.items() if k != "JAX_ENABLE_X64"}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "refused:" in proc.stdout and "ridgedyn.enable_x64()" in proc.stdout and proc.stdout.strip().endswith("True")


def test_the_command_line_sets_x64_and_agg_for_its_own_process():
    import jax

    rc, out, err = _run(["config", "show", "--hash"])
    assert rc == 0 and jax.config.jax_enable_x64 and os.environ["JAX_ENABLE_X64"] == "1"


# ------------------------------------------------------------------ study cache key


def test_study_cache_key_covers_every_source_file(monkeypatch, tmp_path):
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import study_common
    finally:
        sys.path.remove(str(ROOT / "examples"))
    import ridgedyn

    key = study_common.source_key()
    assert key.startswith(ridgedyn.__version__ + "-") and study_common.solver_version() == key
    # a copy of the package: changing any module (here one the old key left out) changes the key
    import shutil

    import quasistatic

    fake = tmp_path / "site"
    for pkg in (ridgedyn, quasistatic):
        shutil.copytree(Path(pkg.__file__).parent, fake / pkg.__name__, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(ridgedyn, "__file__", str(fake / "ridgedyn" / "__init__.py"))
    monkeypatch.setattr(quasistatic, "__file__", str(fake / "quasistatic" / "__init__.py"))
    assert study_common.source_key() == key
    keys = {key}
    for rel in ("ridgedyn/solvers/explicit/setup.py", "ridgedyn/solvers/explicit/mass_scaling.py",
                "ridgedyn/fem/geometry.py", "ridgedyn/config/schema.py", "quasistatic/cascade.py"):
        f = fake / rel
        f.write_text(f.read_text() + "\n# changed\n")
        keys.add(study_common.source_key())
    assert len(keys) == 6
    assert study_common.solver_version() == key   # the process's key stays that of the code it loaded
    monkeypatch.setattr(ridgedyn, "__version__", "999.0")
    assert study_common.source_key().startswith("999.0-")


def test_a_surface_steeper_than_the_small_slope_model_is_refused_or_warned(tmp_path):
    """The contact forces act along -y and x. A 2 mm amplitude read from a file in mm as metres (slope 25) had run;
    now each kind names the key that sets the slope and its bound, a 50 um, 1 um grating (slope 0.126) warns, and
    the shipped fingertip texture (0.049) is quiet."""
    import warnings

    from ridgedyn.physics.surfaces import MAX_SLOPE, SurfaceSlopeWarning, check_slope, steepest_slope

    def check(**kw):
        cfg = SurfaceConfig(**kw)
        return check_slope(cfg, make_surface(cfg))

    # the sine's slope is 2 pi A / wavelength; the bound on the amplitude follows from it
    bound = MAX_SLOPE * 5e-4 / (2 * np.pi)
    with pytest.raises(ConfigError, match=rf"surface\.amplitude must be in \[0, {bound:.4g}\] m for surface\.wavelength"):
        check(kind="sine", amplitude=2e-3, wavelength=5e-4)
    with pytest.raises(ConfigError, match=r"surface\.rms must be in \[0, .*\] m for this spectrum"):
        check(kind="random", rms=5e-5)
    x = np.linspace(0, 0.03, 3001)
    p = _profile(tmp_path, [f"{float(a)!r},{float(b)!r}" for a, b in zip(x, 2e-3 * np.sin(2 * np.pi * x / 5e-4))])
    with pytest.raises(ConfigError, match=r"surface\.file .*steepest slope \|dz/dx\| is 25\.1"):
        check(kind="file", file=str(p))
    with pytest.warns(SurfaceSlopeWarning, match=r"steepest slope \|dz/dx\| is 0\.126"):
        assert check(kind="sine", amplitude=1e-6, wavelength=5e-5) == pytest.approx(2 * np.pi * 1e-6 / 5e-5, rel=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SurfaceSlopeWarning)
        fingertip = load_config(preset="fingertip").surface
        assert 0.04 < check_slope(fingertip, make_surface(fingertip)) < 0.1
        assert steepest_slope(make_surface(SurfaceConfig(kind="flat")))[0] == 0.0
