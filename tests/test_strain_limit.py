"""Small strain in force control: a run whose skin is compressed beyond 20 % of the slab stops there, naming the load.

2 N on the main job's section (27x its 0.075 N) had compressed the 1.79 mm slab by 429 % (a 7.7 mm core travel) and
reported a 20 N mean force with an energy balance error of 4e-13, as if linear elasticity held there.
"""
import numpy as np
import pytest

from cli_capture import run_cli
from ridgedyn.config import load_config
from ridgedyn.physics.strain import (MAX_NOMINAL_STRAIN, compression_share, over_compressed, skin_compression,
                                    slab_height)
from ridgedyn.results.io import read_netcdf


def _samples(c, p=None):
    c = np.asarray(c, float)
    return {"core_position": c, "pressure": np.zeros_like(c) if p is None else np.asarray(p, float),
            "normal_force": np.linspace(0.1, 1.0, c.size)}


def test_the_first_sample_beyond_the_bound_is_named():
    cfg = load_config(overrides={"loading.mode": "force"})
    h = slab_height(cfg)
    assert h == pytest.approx(cfg.geometry.skin_thickness + cfg.geometry.ridge_height)
    lim = MAX_NOMINAL_STRAIN * h
    c = np.array([0.0, 0.5, 0.99, 1.01, 2.0, 0.5]) * lim
    i, why = over_compressed(cfg, _samples(c))
    assert i == 3 and "lower loading.normal_force" in why and "20.2% of the slab" in why and "force of 0.64 N" in why   # the force there
    assert over_compressed(cfg, _samples(c[:3])) is None
    assert over_compressed(cfg, _samples([0.0, np.nan]))[0] == 1                 # a NaN is no answer either
    # displacement control is checked before the run, on loading.indentation
    assert over_compressed(load_config(), _samples(c)) is None


def test_a_fluid_core_counts_the_skin_not_the_fluid():
    """On a fluid core the core's travel includes the layer's thinning t_f p / K_f, which is not skin strain."""
    cfg = load_config(overrides={"loading.mode": "force", "core.model": "fluid", "core.fluid_bulk_modulus": 1e6,
                                 "core.fluid_thickness": 2e-3})
    lim = MAX_NOMINAL_STRAIN * slab_height(cfg)
    p = np.array([0.0, 1e5])                     # 1e5 Pa thins the 2 mm layer by 0.2 mm
    np.testing.assert_allclose(skin_compression(cfg, [0.0, 2e-4], p), [0.0, 0.0], atol=1e-18)
    assert over_compressed(cfg, _samples([0.0, lim + 1.9e-4], p)) is None
    assert over_compressed(cfg, _samples([0.0, lim + 2.1e-4], p))[0] == 1


def test_the_largest_compression_is_the_samples_in_force_control_and_the_indentation_else():
    """``summary.json``'s ``max_compression``: the share of the slab that the skin is compressed by at most."""
    cfg = load_config(overrides={"loading.mode": "force", "core.model": "fluid", "core.fluid_bulk_modulus": 1e6,
                                 "core.fluid_thickness": 2e-3})
    h = slab_height(cfg)
    # the core travels 0.1, 0.3, 0.25 mm; 1e5 Pa thins the layer by 0.2 mm at the second sample: the skin 0.1 mm there
    share = compression_share(cfg, [1e-4, 3e-4, 2.5e-4], [0.0, 1e5, 0.0])
    assert share == pytest.approx(2.5e-4 / h, rel=1e-12)
    assert np.isnan(compression_share(cfg, [1e-4, np.nan], [0.0, 0.0])) and compression_share(cfg, [], []) == 0.0
    disp = load_config(overrides={"loading.indentation": 5e-5})
    assert compression_share(disp, [1e-3], [0.0]) == pytest.approx(5e-5 / slab_height(disp), rel=1e-12)


def test_an_overloaded_force_controlled_run_stops_with_its_samples(tmp_path, modal_cache):
    """20 N on the main job's section: it stops within the load ramp, exit 1, one error line naming
    loading.normal_force, the samples up to it written; the section's own load runs on (the main job's test)."""
    out = tmp_path / "run"
    # every candidate in the solve from the start: the overload presses them all, and the section's own slots would
    # grow twice (151, 189, 201), compiling the chunk three times for a test of the stop
    rc, _, err = run_cli(["dynamic", "--preset", "fingertip_section", "--set", "loading.normal_force=20",
                          "--set", "dynamic.modal_reach=0", "--set", "dynamic.duration=0.003",
                          "--set", "dynamic.modal_contact_slots=1",
                          "--set", "output.figures=false", "--no-progress", "-o", str(out)])
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert rc == 1 and "Traceback" not in err and len(lines) == 1
    assert "the skin is compressed by" in lines[0] and "lower loading.normal_force = 20 N" in lines[0]
    ds = read_netcdf(out / "dynamic.nc")
    assert ds.attrs["complete"] == 0 and 1 <= ds.sizes["time"] < 60
    c = ds["core_position"].values
    h = slab_height(load_config(preset="fingertip_section"))
    assert c[-1] > MAX_NOMINAL_STRAIN * h and np.all(c[:-1] <= MAX_NOMINAL_STRAIN * h)
    skin = skin_compression(load_config(preset="fingertip_section"), c, ds["pressure"].values)   # less the fluid's
    assert ds.attrs["max_compression"] == pytest.approx(skin.max() / h, rel=1e-12) and ds.attrs["max_compression"] > 0.2


def test_a_batch_returns_a_stopped_point_instead_of_raising(modal_cache):
    """A sweep's batch runs modal points one by one; a point that stopped had raised out of the whole batch, where the
    batch's documented contract is to return it incomplete with its message in ``attrs["blowup"]``."""
    from ridgedyn.solvers.run import run_batch

    over = load_config(preset="fingertip_section", overrides={"loading.normal_force": 20.0, "dynamic.modal_reach": 0.0,
                                                               "dynamic.modal_contact_slots": 1.0,   # as above
                                                               "dynamic.duration": 0.002, "output.figures": False})
    (ds,) = run_batch([over], progress=False)
    assert ds.attrs["complete"] == 0 and "lower loading.normal_force = 20 N" in ds.attrs["blowup"]
