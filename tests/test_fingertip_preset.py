"""The ``fingertip`` preset: its values, the contact band it meshes, and the grating line at v / Lambda."""
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics.indentation import indent_to_force
from ridgedyn.physics.viscoelastic import PronySeries  # noqa: F401 (the preset's material exists)
from ridgedyn.solvers.explicit.setup import SurfaceSamplingWarning, check_surface_sampling, contact_dofs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))


def test_fingertip_values_are_in_their_physical_ranges():
    c = load_config(preset="fingertip")
    assert 0.5 <= c.loading.normal_force <= 1.0 and c.loading.mode == "force"
    assert 0.02 <= c.scan.velocity <= 0.2
    v = c.scan.velocity
    assert 60 <= v / c.surface.lambda_max and v / c.surface.lambda_min <= 500  # the texture maps into the Pacinian band
    assert c.mesh.contact_spacing <= 50e-6 / 8                                # 8 spacings per 50 um
    assert c.material.model == "prony" and c.core.model == "fluid" and c.geometry.ridge_profile == "rounded"
    # crest radius from the ridge geometry: curvature radius of a sinusoid of the same period and height
    g = c.geometry
    assert abs(g.ridge_period ** 2 / (2 * np.pi ** 2 * g.ridge_height) / g.tip_radius - 1) < 0.01
    assert load_config(preset="thesis") == load_config()                      # the thesis stays the thesis


@pytest.fixture(scope="module")
def small_fingertip():
    cfg = load_config(preset="fingertip", overrides={"geometry.n_ridges": 2})
    return cfg, build_model(cfg)


def test_fingertip_band_samples_a_50um_texture(small_fingertip):
    cfg, m = small_fingertip
    cd = contact_dofs(m, cfg.contact.nodes)
    fine = cfg.replace(**{"surface.kind": "sine", "surface.wavelength": 50e-6})
    with warnings.catch_warnings():
        warnings.simplefilter("error", SurfaceSamplingWarning)
        n = check_surface_sampling(fine, m, cd)
    assert n >= 8
    with pytest.warns(SurfaceSamplingWarning):
        check_surface_sampling(fine.replace(**{"surface.wavelength": 15e-6}), m, cd)


def test_fingertip_band_covers_the_static_patch(small_fingertip):
    """Under its share of 0.75 N, with the modulus relaxed for 0.25 s (the longest run), every node in contact
    lies inside the band: the patches come from the load and the band holds them."""
    cfg, _ = small_fingertip
    mat = cfg.material
    g = np.array([mat.prony_g1, mat.prony_g2, mat.prony_g3])
    tau = np.array([mat.prony_tau1, mat.prony_tau2, mat.prony_tau3])
    relaxed = mat.youngs_modulus * (1 - g.sum() + np.sum(g * np.exp(-0.25 / tau)))
    m = build_model(cfg.replace(**{"material.youngs_modulus": float(relaxed), "geometry.n_ridges": 1}))
    r = indent_to_force(m, cfg.loading.normal_force / 20, rtol=1e-3)
    assert 0.75 * cfg.mesh.contact_band > r.halfwidth.max() > 5 * cfg.mesh.contact_spacing  # measured 51.2 um (2 ridges)
    assert np.all(r.active.sum() > 15)


def test_grating_line_sits_at_v_over_lambda():
    """Two ridges of the fingertip (their share of the load and of the core) on a 50 um sine grating at
    200 mm/s, reduced-order solver, 20 ms analysed after 57 ms of ramps and settling: the fluid
    pressure's strongest peak is in the bin of v / Lambda (4 kHz), and nearly all its power is in the
    harmonics of v / Lambda. Measured: peak 4000 Hz, line share 0.77, harmonics 0.9999
    (docs/studies-fingertip.md, section 3)."""
    lam = 50e-6
    from study_fingertip_gratings import grating_config, grating_line

    from ridgedyn.solvers.run import run_dynamic

    cfg = grating_config(lam, 0.2, 2, 20e-3)
    ds = run_dynamic(cfg, progress=False)
    res = grating_line(ds, cfg, "pressure", fmin=0.5 * 0.2 / lam)
    assert res["in_bin"] and res["harmonic"] == 1, res["peak"]
    assert res["line_share"] > 0.5 and res["comb_share"] > 0.99, (res["line_share"], res["comb_share"])


def test_the_gratings_study_converges_in_the_modal_step():
    """The 200 um grating at 100 mm/s of the gratings study (two ridges, 20 ms analysed) at the default
    modal step (1/8 of the sample period, 6.25 us) and at half of it: every node slips at both steps,
    the strongest peak stays at v / Lambda = 500 Hz, and the line power moves by 0.005 % (measured
    8343.2 -> 8343.6 Pa^2 on 2026-12-23; docs/studies-fingertip.md, section 6)."""
    lam, v = 200e-6, 0.1
    from study_fingertip_gratings import analysed_duration, grating_config, grating_line

    from ridgedyn.solvers.run import run_dynamic, summarize

    analysed = analysed_duration(lam, v, 20e-3, 10.0, 0.1)
    lines = []
    for extra in (["dynamic.modal_dt=0"], ["dynamic.modal_dt=3.125e-6"]):
        cfg = grating_config(lam, v, 2, analysed, extra=extra)
        ds = run_dynamic(cfg, progress=False)
        assert summarize(ds)["stick_fraction"] == 0.0, extra
        res = grating_line(ds, cfg, "pressure", fmin=0.5 * v / lam)
        assert res["peak"] == pytest.approx(v / lam, abs=res["df"]), (extra, res["peak"])
        lines.append(res["line_power"])
    assert lines[1] == pytest.approx(lines[0], rel=5e-4), lines
