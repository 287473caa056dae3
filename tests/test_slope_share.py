"""The small-slope contact's left-out share of the tangential force: its estimate from a run's records, and the
warning on a friction-force spectrum that it dominates (the main job's section) but not where the friction's own
stick-slip vibration does (the ``dynamic`` preset)."""
import warnings

import numpy as np
import pytest
import xarray as xr

from ridgedyn.apps.slope_share import SHARE_LIMIT, SmallSlopeForceWarning, normal_share
from ridgedyn.config import load_config
from ridgedyn.physics.scan import scan_of


def test_the_share_of_one_sliding_node_on_a_sine_is_fn_times_its_slope():
    cfg = load_config(preset="dynamic", overrides={"surface.kind": "sine", "surface.amplitude": 1e-6,
                                                   "surface.wavelength": 2e-4, "scan.velocity": 0.05})
    t = np.arange(1, 401) / 20000.0
    x = np.array([1.234e-3, 2.0e-3])
    fn = np.c_[np.full(t.size, 0.1), np.full(t.size, 0.05)]
    ds = xr.Dataset({"contact_fn": (("time", "contact"), fn)}, coords={"time": t, "contact_x": ("contact", x)})
    s = np.asarray(scan_of(cfg).position(t))
    k = 2 * np.pi / 2e-4
    want = sum(f * 1e-6 * k * np.cos(k * (xx - s)) for f, xx in ((0.1, x[0]), (0.05, x[1])))
    np.testing.assert_allclose(normal_share(ds, cfg), want, atol=np.pi / 1024 * 0.15 * 1e-6 * k)   # the 1024-point table
    assert normal_share(ds, load_config()) is None    # a flat surface has no share


def _friction_spectrum(tmp_path, preset, overrides):
    from ridgedyn.apps.spectrum_report import write_spectrum
    from ridgedyn.solvers.run import run_dynamic

    cfg = load_config(preset=preset, overrides={**overrides, "output.figures": False})
    ds = run_dynamic(cfg, progress=False)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = write_spectrum(ds, "friction_force", tmp_path, cfg)
    return res, [w for w in rec if w.category is SmallSlopeForceWarning]


def test_the_main_jobs_sliding_section_warns_in_the_small_slope_frame_and_the_surface_frame_carries_the_share(
        tmp_path, modal_cache):
    """No node sticks, so the small-slope friction is mu Fn and the texture's share dominates: the estimate is 2.28e3x
    its band power. The section in the surface's frame (the preset's) is quiet, and its friction force carries the
    share: measured 2.45e3x the small-slope band over this record (2.8e3x over 80 ms), the first-order estimate
    to 7 %."""
    ov = {"surface.kind": "random", "dynamic.duration": 0.05, "spectrum.start_time": 0.03}
    small, rec = _friction_spectrum(tmp_path / "a", "fingertip_section", {**ov, "contact.frame": "small_slope"})
    assert small["normal_share_ratio"] > 100 and len(rec) == 1 and "not a tangential force's" in str(rec[0].message)
    surface, rec = _friction_spectrum(tmp_path / "b", "fingertip_section", ov)
    assert surface["normal_share_ratio"] is None and not rec
    measured = surface["band_power"] / small["band_power"]
    assert 0.85 < measured / small["normal_share_ratio"] < 1.15


def test_a_stick_slip_run_is_quiet(tmp_path, modal_cache):
    """The ``dynamic`` preset's random surface: the friction's own vibration dominates (estimate 0.045; the
    slope-consistent run moved the band by -4.9 %)."""
    res, rec = _friction_spectrum(tmp_path, "dynamic", {"geometry.n_ridges": 4, "surface.kind": "random",
                                                       "dynamic.duration": 0.06, "spectrum.start_time": 0.01})
    assert res["normal_share_ratio"] < SHARE_LIMIT and not rec
