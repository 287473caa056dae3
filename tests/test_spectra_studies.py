"""The study scripts' analysis pipeline, end to end on SYNTHETIC runs (not physics).

``ridgedyn.solvers.run.run_dynamic`` is replaced by a generator of signals with
known lines (v/Lambda on gratings, v/ridge_period on ridged skin, a broadband
floor on smooth skin), so these tests check that each study runs, caches,
finds the lines that are there, applies the smooth-skin convergence rule and
writes its tables -- nothing about the solver.
"""
import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def synthetic_run(cfg, **_):
    fs = cfg.dynamic.sample_rate
    t = np.arange(int(round(cfg.dynamic.duration * fs))) / fs
    rng = np.random.default_rng(cfg.surface.seed)
    v = cfg.scan.velocity
    p = 200.0 + 0.01 * rng.standard_normal(t.size)
    if cfg.surface.kind == "sine":
        p += 1.0 * np.sin(2 * np.pi * v / cfg.surface.wavelength * t)
    if cfg.geometry.ridge_profile != "flat":
        p += 0.5 * np.sin(2 * np.pi * v / cfg.geometry.ridge_period * t + 0.3)
    else:
        p += 0.05 * np.sin(2 * np.pi * v / cfg.geometry.ridge_period * t + 0.3)
    fn = np.full(t.size, cfg.loading.normal_force)
    ff = 0.2 * fn + 1e-3 * np.sin(2 * np.pi * v / 2.8e-6 * t)
    return xr.Dataset({"pressure": ("time", p, {"units": "Pa"}), "base_sensor_pressure": ("time", 2 * p, {"units": "Pa"}),
                       "normal_force": ("time", fn, {"units": "N"}), "friction_force": ("time", ff, {"units": "N"})},
                      coords={"time": t})


@pytest.fixture
def fake_solver(monkeypatch):
    mod = types.ModuleType("ridgedyn.solvers.run")
    mod.run_dynamic = synthetic_run
    monkeypatch.setitem(sys.modules, "ridgedyn.solvers.run", mod)
    import ridgedyn
    monkeypatch.setattr(ridgedyn, "dynamics", mod, raising=False)
    monkeypatch.syspath_prepend(str(EXAMPLES))
    yield


def test_wavelength_sweep_finds_v_over_lambda(fake_solver, tmp_path):
    import study_wavelength_sweep as s

    assert s.main(["--tiny", "--duration", "0.03", "--wavelengths", "0.25e-3", "0.5e-3", "-o", str(tmp_path / "w"),
                   "--cache", str(tmp_path / "runs")]) == 0
    data = json.loads((tmp_path / "w" / "wavelength_sweep.json").read_text())
    assert data["slope"]["pressure"] == pytest.approx(1.0, abs=0.02)
    assert (tmp_path / "w" / "spectra.png").is_file()
    assert len(list((tmp_path / "runs").glob("*.nc"))) == 2


def test_smooth_vs_ridged_convergence_rule_and_ratio(fake_solver, tmp_path):
    import study_smooth_vs_ridged as s

    assert s.main(["--tiny", "--levels", "3", "--ridged-levels", "1", "-o", str(tmp_path / "s"),
                   "--cache", str(tmp_path / "runs")]) == 0
    data = json.loads((tmp_path / "s" / "smooth_vs_ridged.json").read_text())
    d = data["pressure"]
    assert d["converged"]  # the synthetic smooth signal does not depend on the mesh
    assert d["ratio_ridge_line"] == pytest.approx((0.5 / 0.05) ** 2, rel=0.05)
    assert "converged" in (tmp_path / "s" / "smooth_vs_ridged.md").read_text()


def test_scheibert_and_speed_and_qs_scripts_run(fake_solver, tmp_path):
    import study_quasistatic_vs_dynamic as q
    import study_scheibert as sc
    import study_speed_sweep as sp

    cache = str(tmp_path / "runs")
    assert sc.main(["--tiny", "--levels", "2", "--ridged-levels", "1", "-o", str(tmp_path / "sc"), "--cache", cache]) == 0
    amp = json.loads((tmp_path / "sc" / "scheibert.json").read_text())["pressure"]["amplification_at_ridge_frequency"]
    assert amp == pytest.approx(100.0, rel=0.05)
    assert sp.main(["--tiny", "--speeds", "0.05", "0.1", "-o", str(tmp_path / "sp"), "--cache", cache]) == 0
    runs = json.loads((tmp_path / "sp" / "speed_sweep.json").read_text())["runs"]
    assert [r["in_pacinian_band"] for r in runs if r["signal"] == "pressure"] == [True, True]
    assert q.main(["--tiny", "--damping", "0.05", "--sample-rate", "40000", "--band", "1000", "20000",
                   "-o", str(tmp_path / "q"), "--cache", cache]) == 0
    assert (tmp_path / "q" / "quasistatic_vs_dynamic.md").is_file()
