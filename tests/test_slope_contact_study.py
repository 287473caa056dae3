"""The measurement behind the small-slope contact's documented limits (benchmarks/study_slope_contact.py), at CI size:
the tilted corrector is the shipped one on a flat surface, and where every node slides on a texture it changes the
tangential force's vibration several-fold while the pressure moves by a few per cent."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import study_slope_contact as study  # noqa: E402


def test_on_a_flat_surface_the_tilted_corrector_is_the_shipped_one():
    ov = {"geometry.n_ridges": 3, "dynamic.duration": 0.004, "loading.ramp_time": 1e-3}
    a, _ = study.run("dynamic", ov, tilted=False)
    b, _ = study.run("dynamic", ov, tilted=True)
    for k in ("contact_fn", "contact_ft", "pressure", "friction_force"):
        np.testing.assert_allclose(b[k].values, a[k].values, rtol=1e-12, atol=1e-18, err_msg=k)


def test_a_sliding_run_on_a_texture():
    """Measured: friction force 3.73x, pressure 0.961 (mu = 0.05, the dynamic preset's random surface)."""
    r = study.compare("dynamic", study.CASES[1][2])
    assert r["friction_force"]["band_ratio"] > 2.0
    assert 0.9 < r["pressure"]["band_ratio"] < 1.1
    assert r["pressure"]["mean"] == pytest.approx(r["pressure"]["mean_shipped"], rel=1e-3)
