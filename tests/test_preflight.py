"""The validation pass before any run (ridgedyn.physics.preflight): bad input is refused in seconds, before
any stage writes anything, with one line naming the key; the DOF estimate is checked against real meshes."""
import itertools
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

from cli_capture import run_cli
from ridgedyn.config import ConfigError, load_config
from ridgedyn.fem.assembly import assemble_elasticity
from ridgedyn.fem.geometry import RidgeGeometry
from ridgedyn.fem.mesh import build_mesh, estimate_dofs
from ridgedyn.physics.preflight import check_dynamic, check_time_step, preflight

#: the DOF estimate is within this factor of the real count (measured: 0.75 .. 1.12 on these meshes)
DOF_FACTOR = 1.5


def _run(argv):
    """``(exit status, stdout, stderr, wall seconds)`` of the command line on ``argv``."""
    t0 = time.perf_counter()
    return (*run_cli(argv), time.perf_counter() - t0)


CASES = list(itertools.product(["thesis", "dynamic"], [
    {"geometry.n_ridges": 3}, {"geometry.n_ridges": 7, "mesh.tip_refinement": 5},
    {"geometry.n_ridges": 4, "mesh.tip_refinement": 3, "mesh.tip_refinement_radius": 300e-6},
    {"geometry.n_ridges": 4, "mesh.size": 5e-5}, {"geometry.n_ridges": 4, "mesh.tip_refinement": 8},
    {"geometry.n_ridges": 5, "geometry.ridge_profile": "flat", "contact.nodes": "surface"},
]))


@pytest.mark.parametrize("preset,ov", CASES, ids=[f"{p}-{i}" for i, (p, _) in enumerate(CASES)])
def test_dof_estimate_matches_real_meshes(preset, ov):
    cfg = load_config(preset=preset, overrides=ov)
    g = RidgeGeometry.from_config(cfg.geometry)
    fe = assemble_elasticity(build_mesh(g, cfg.mesh).mesh, E=1.0, nu=0.3, rho=1.0, depth=1.0, plane="strain")
    ratio = estimate_dofs(g, cfg.mesh) / fe.ndof
    assert 1 / DOF_FACTOR < ratio < DOF_FACTOR, ratio


def test_dof_estimate_of_the_default_uniform_mesh_is_exact():
    cfg = load_config(preset="dynamic")
    g = RidgeGeometry.from_config(cfg.geometry)
    fe = assemble_elasticity(build_mesh(g, cfg.mesh).mesh, E=1.0, nu=0.3, rho=1.0, depth=1.0, plane="strain")
    assert estimate_dofs(g, cfg.mesh) == fe.ndof


@pytest.mark.parametrize("sets", [["mesh.size=1e-30"], ["geometry.n_ridges=400", "mesh.size=1e-6"],
                                  ["mesh.size=5e-324"]])
@pytest.mark.parametrize("command", ["mesh", "modes", "quasistatic", "dynamic", "run"])
def test_unbuildable_mesh_refused_within_seconds(tmp_path, command, sets):
    argv = [command, *[a for s in sets for a in ("--set", s)]] + ([] if command == "modes" else ["-o", str(tmp_path / "o")])
    rc, out, err, wall = _run(argv)
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err
    assert "mesh.max_dofs" in lines[0] and "mesh.size" in lines[0] and "--set mesh.max_dofs=" in lines[0]
    assert wall < 10.0
    assert not (tmp_path / "o").exists()  # refused before anything was written


def test_max_dofs_is_honoured_and_can_be_raised():
    cfg = load_config(overrides={"geometry.n_ridges": 3})
    n = preflight(cfg, ["mesh"]).dofs
    with pytest.raises(ConfigError, match="mesh.max_dofs"):
        preflight(cfg.replace(**{"mesh.max_dofs": int(n) - 1}), ["mesh"])
    with pytest.raises(ConfigError, match="mesh.max_dofs"):  # build_mesh checks too (Python API)
        build_mesh(RidgeGeometry.from_config(cfg.geometry), cfg.replace(**{"mesh.max_dofs": int(n) - 1}).mesh)
    assert preflight(cfg.replace(**{"mesh.max_dofs": int(n) + 1}), ["mesh"]).dofs == n


def test_real_process_refuses_a_huge_mesh():
    proc = subprocess.run([sys.executable, "-m", "ridgedyn", "modes", "--set", "geometry.n_ridges=400",
                           "--set", "mesh.size=1e-6"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "mesh.max_dofs" in proc.stderr


def test_main_job_validates_every_stage_before_the_first(tmp_path):
    """``run --preset dynamic``: the quasi-static stage cannot use surface contact: exit 2, nothing written."""
    rc, out, err, wall = _run(["run", "--preset", "dynamic", "-o", str(tmp_path / "job"), "--no-progress"])
    assert rc == 2 and "contact.nodes" in err and "quasistatic" in err and "--skip quasistatic" in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "job").exists()


def test_main_job_refuses_a_bad_dynamic_stage_before_the_mesh_stage(tmp_path):
    rc, out, err, wall = _run(["run", "--set", "geometry.n_ridges=3", "--set", "dynamic.sample_rate=1e9",
                               "-o", str(tmp_path / "job"), "--no-progress"])
    assert rc == 2 and "dynamic.sample_rate" in err and not (tmp_path / "job").exists()


def test_main_job_spectrum_band_above_nyquist_refused_first(tmp_path):
    # 1 kHz: twice the main job's texture line (50 mm/s over 0.1 mm), so the dynamic stage passes its checks
    rc, out, err, wall = _run(["run", "--set", "geometry.n_ridges=3", "--set", "dynamic.sample_rate=1000",
                               "--set", "spectrum.band_high=600", "-o", str(tmp_path / "job"), "--no-progress"])
    assert rc == 2 and "spectrum.band_high" in err and "500" in err and not (tmp_path / "job").exists()


def test_absurd_sample_rate_refused_naming_both_steps(tmp_path):
    rc, out, err, wall = _run(["dynamic", "--set", "geometry.n_ridges=3", "--set", "dynamic.solver=explicit",
                               "--set", "dynamic.sample_rate=1e9", "-o", str(tmp_path / "o"), "--no-progress"])
    line = err.strip().splitlines()[-1]
    assert rc == 2 and "dynamic.sample_rate" in line and "dt = 1e-09 s" in line and "stable step" in line
    assert wall < 10.0
    assert not (tmp_path / "o").exists()  # refused before the output folder is made
    # the modal solver (the default) bounds it by its cutoff instead
    rc, out, err, wall = _run(["dynamic", "--set", "geometry.n_ridges=3", "--set", "dynamic.sample_rate=1e9",
                               "-o", str(tmp_path / "o"), "--no-progress"])
    line = err.strip().splitlines()[-1]
    assert rc == 2 and line.startswith("config error: dynamic.sample_rate must be in (0, 400000] Hz")
    assert "dynamic.modal_cutoff" in line and wall < 10.0 and not (tmp_path / "o").exists()


def test_a_sample_period_longer_than_the_run_is_refused(tmp_path):
    """At 1 Hz a 50 ms run had run one whole 1 s sample (at a modal step of 0.125 s) and then crashed in tqdm."""
    rc, out, err, wall = _run(["dynamic", "--set", "geometry.n_ridges=3", "--set", "dynamic.sample_rate=1",
                               "-o", str(tmp_path / "o"), "--no-progress"])
    assert rc == 2 and err.strip() == ("config error: dynamic.sample_rate must be at least 40 Hz (2 samples in "
                                       "dynamic.duration = 0.05 s), got 1.0")
    assert wall < 10.0 and not (tmp_path / "o").exists()
    preflight(load_config(overrides={"dynamic.sample_rate": 40.0}), ["dynamic"])          # the boundary passes
    # a duration that no sample rate could fill with two samples names the duration
    with pytest.raises(ConfigError, match=r"^dynamic\.duration must be at least 0\.0001 s \(2 samples at dynamic\."
                                          r"sample_rate = 20000 Hz\), got 1e-300$"):
        preflight(load_config(overrides={"dynamic.duration": 1e-300}), ["dynamic"])


def test_an_indentation_past_small_strain_is_refused_and_a_large_one_warned(tmp_path):
    """The slab is 1.786 mm high (1/16 + 1/128 in): 1 mm (56 %) had run as if linear elasticity held."""
    from ridgedyn.physics.preflight import LargeStrainWarning, check_strain

    rc, out, err, wall = _run(["dynamic", "--set", "loading.indentation=1e-3", "-o", str(tmp_path / "o"),
                               "--no-progress"])
    assert rc == 2 and err.strip() == ("config error: loading.indentation must be in [0, 0.000357188] m (20% of the "
                                       "slab's height geometry.skin_thickness + geometry.ridge_height = 0.00178594 m: "
                                       "the skin is linear elastic, small strain), got 0.001 (56%)")
    assert wall < 10.0 and not (tmp_path / "o").exists()
    with pytest.raises(ConfigError, match=r"loading\.indentation must be in"):
        preflight(load_config(overrides={"loading.indentation": 4e-4}), ["quasistatic"])      # 22 %: the cascade too
    with pytest.warns(LargeStrainWarning, match=r"compresses the slab by 11\.2% of its height"):
        check_strain(load_config(overrides={"loading.indentation": 2e-4}))
    with warnings.catch_warnings():
        warnings.simplefilter("error", LargeStrainWarning)
        check_strain(load_config(overrides={"loading.indentation": 8e-5}))                 # 4.5 %: quiet
        check_dynamic(load_config(preset="fingertip", overrides={"loading.indentation": 1e-3}))   # force control


def test_time_step_rule_boundary():
    cfg = load_config()
    dt_stable = 1e-6
    check_time_step(cfg.replace(**{"dynamic.sample_rate": 0.99e7}), dt_stable)   # 10.1x: dt = T / n_sub, fine
    with pytest.raises(ConfigError, match=r"dynamic.sample_rate must be in \(0, 1e\+07\] Hz"):
        check_time_step(cfg.replace(**{"dynamic.sample_rate": 1.01e7}), dt_stable)


@pytest.mark.parametrize("ov,key", [
    ({"geometry.ridge_profile": "flat"}, "contact.nodes"),
    ({"dynamic.probe_depth": 0.002}, "dynamic.probe_depth"),
    ({"output.field_rate": 3000.0}, "output.field_rate"),
    ({"scan.profile": "reverse", "scan.reverse_time": 1e-3}, "scan.reverse_time"),
    ({"surface.kind": "random", "surface.lambda_min": 3e-3}, "surface.lambda_min"),
    ({"surface.kind": "random", "surface.lambda_max": 0.05}, "surface.lambda_max"),
    ({"surface.kind": "random", "surface.lambda_min": 1e-9, "surface.lambda_max": 2e-9}, "surface.lambda_min"),
    ({"surface.kind": "random", "surface.lambda_min": 1e-5, "surface.length": 1.0, "surface.points_per_lambda_min": 1024},
     "surface.lambda_min must be at least 6.1e-05 m for surface.length = 1 m and surface.points_per_lambda_min = 1024"),
    ({"surface.kind": "file"}, "surface.file"),
    ({"geometry.ridge_profile": "trapezoid", "mesh.size": 1e-2}, "mesh.size"),
    ({"geometry.ridge_profile": "trapezoid", "geometry.top_width": 1e-5}, "geometry.top_width"),
])
def test_dynamic_stage_checks_before_meshing(ov, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        preflight(load_config(overrides={"contact.nodes": "surface", **ov} if "contact.nodes" not in key
                              else ov), ["mesh", "dynamic"])


@pytest.mark.parametrize("ov,key", [
    ({"contact.nodes": "surface"}, "contact.nodes"),
    ({"geometry.ridge_profile": "flat"}, "geometry.ridge_profile"),
    ({"friction.weakening_velocity": 0.01}, "friction.weakening_velocity"),
    ({"friction.pressure_exponent": 0.5}, "friction.pressure_exponent"),
    ({"loading.curvature": "thesis", "loading.curvature_radius": 1e-4}, "loading.curvature_radius"),
    # no tip pressed: the cascade had reported its step as a slip wavelength (0.8 um, two steps)
    ({"loading.indentation": 0.0}, r"loading.indentation must be in (0, 0.000357188] m for the quasi-static"),
])
def test_quasistatic_stage_checks(ov, key):
    import re
    with pytest.raises(ConfigError, match=re.escape(key)):
        preflight(load_config(overrides=ov), ["quasistatic"])


@pytest.mark.parametrize("solver", ["explicit", "modal"])
def test_probe_depth_zero_is_allowed_as_documented(solver, tmp_path, monkeypatch):
    """Depth 0 (probes at the ridge roots) passes the checks, and both solvers' set-ups accept it (the
    modal set-up once refused it with a message that allowed it)."""
    from ridgedyn.solvers.run import build_any_setup
    monkeypatch.setenv("RIDGEDYN_CACHE_DIR", str(tmp_path))
    cfg = load_config(preset="dynamic", overrides={"dynamic.probe_depth": 0.0, "geometry.n_ridges": 2,
                                                   "dynamic.solver": solver})
    preflight(cfg, ["dynamic"])
    su = build_any_setup(cfg)
    assert su.n_samples > 0


def test_sweep_refuses_a_bad_point_before_any_point_runs(tmp_path):
    from ridgedyn.apps.sweep import run_sweep

    base = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 1e-3})
    with pytest.raises(ConfigError, match=r"dynamic\.sample_rate.*sweep point|mesh\.max_dofs.*sweep point"):
        run_sweep(base, ["mesh.size=1e-4,1e-30"], "dynamic", tmp_path / "s", workers=1, progress=False)
    assert not (tmp_path / "s").exists()


def test_large_mesh_is_announced_before_meshing(capsys):
    from ridgedyn.cli.commands.common import check_stages

    check_stages(load_config(overrides={"mesh.size": 2e-5}), ["mesh"], "mesh")
    err = capsys.readouterr().err
    assert err.startswith("mesh: input checked; building a mesh of about") and "DOFs" in err
    check_stages(load_config(), ["mesh"], "mesh")
    assert capsys.readouterr().err == ""
    assert np.isfinite(preflight(load_config(), ["mesh"]).memory_bytes)


def test_modal_sampling_far_above_its_cutoff_is_refused_before_meshing():
    """The modal solver has no stability limit to refuse a huge sample rate (1e9 Hz would run 6e7 samples
    of the main job); it refuses a Nyquist frequency above 10x its cutoff, naming the range."""
    cfg = load_config(preset="fingertip_section")
    top = 20 * cfg.dynamic.modal_cutoff
    check_dynamic(cfg.replace(**{"dynamic.sample_rate": top}))
    with pytest.raises(ConfigError, match=r"dynamic.sample_rate must be in \(0, 400000\] Hz with dynamic.solver"):
        check_dynamic(cfg.replace(**{"dynamic.sample_rate": top * 1.01}))
    check_dynamic(cfg.replace(**{"dynamic.sample_rate": 1e6, "dynamic.solver": "explicit"}))   # its own rule


@pytest.mark.parametrize("profile,turn,says", [("reverse", 0.06, "reversal at 0.06 s"),
                                               ("vshape", 0.046, r"first turn-back \(loading.ramp_time \+ reverse_time\) at 0.051 s")])
def test_a_scan_that_turns_back_after_the_run_says_so(profile, turn, says):
    """A reversal after the end of the run never happens: the run had recorded a constant (or one-way) scan under the
    profile's name without a word. It stays allowed (the first part of a longer protocol, as the examples' 10 ms
    regression runs are) and warns; a turn inside the run, and the automatic one, are quiet."""
    import warnings

    from ridgedyn.physics.preflight import ScanTurnWarning

    cfg = load_config(overrides={"scan.profile": profile, "scan.reverse_time": turn})
    with pytest.warns(ScanTurnWarning, match=says + r" is after the end of the run \(dynamic.duration = 0.05 s\)"):
        preflight(cfg, ["dynamic"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScanTurnWarning)
        preflight(cfg.replace(**{"dynamic.duration": turn + 0.01}), ["dynamic"])
        preflight(cfg.replace(**{"scan.reverse_time": 0.0}), ["dynamic"])


def test_a_modal_cutoff_below_the_converged_one_warns():
    """At 10 kHz the default random surface's band power was 23.5 % low (docs/theory/modal.md); nothing said so."""
    from ridgedyn.physics.preflight import CONVERGED_CUTOFF, ModalCutoffWarning

    assert CONVERGED_CUTOFF == load_config().dynamic.modal_cutoff == 20e3
    with pytest.warns(ModalCutoffWarning, match=r"dynamic\.modal_cutoff = 10000 Hz is below the 20000 Hz .* 23\.5 % low"):
        preflight(load_config(preset="dynamic", overrides={"dynamic.modal_cutoff": 1e4}), ["dynamic"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModalCutoffWarning)
        preflight(load_config(preset="dynamic", overrides={"dynamic.modal_cutoff": 4e4}), ["dynamic"])
        preflight(load_config(preset="dynamic", overrides={"dynamic.modal_cutoff": 1e3, "dynamic.solver": "explicit"}),
                  ["dynamic"])   # the explicit solver has no cutoff


def test_a_modal_step_longer_than_the_converged_one_warns():
    """12.5 us halved a stick-slip grating's stick fraction (docs/theory/modal.md); the step is judged as the set-up
    rounds it (7e-6 s at 20 kHz divides the 50 us sample into 8 steps of 6.25 us: quiet)."""
    from ridgedyn.physics.preflight import CONVERGED_MODAL_DT, ModalStepWarning
    from ridgedyn.solvers.modal.setup import DEFAULT_DT

    assert DEFAULT_DT == CONVERGED_MODAL_DT == 6.25e-6
    with pytest.warns(ModalStepWarning, match=r"dynamic\.modal_dt = 1\.25e-05 s gives a step of 1\.25e-05 s"):
        preflight(load_config(preset="dynamic", overrides={"dynamic.modal_dt": 12.5e-6}), ["dynamic"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModalStepWarning)
        for dt in (0.0, 3.125e-6, 6.25e-6, 7e-6):
            preflight(load_config(preset="dynamic", overrides={"dynamic.modal_dt": dt}), ["dynamic"])
