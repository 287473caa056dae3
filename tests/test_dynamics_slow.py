"""The full verification studies of the dynamic solver: benchmarks, not CI (``pytest -m slow``; this file
about 20 min serially on 2 cores, 10 min with ``-n 2``, 2026-12-24).

Time-step convergence, mesh convergence of the band of interest, and what selective mass scaling does
to the band of interest, at the sizes the documentation quotes. (The slow-speed limit against the
quasi-static kinetic-Coulomb cascade is cheap at its full size and runs in the tier.) Each prints the numbers it checks (run with ``-s`` to see them).
CI runs the reduced configurations of the same checks in ``tests/test_verification.py`` (marker
``verification``, see docs/verification-tier.md); these full ones are deselected by default.
"""
import functools

import numpy as np
import pytest
from scipy.signal import find_peaks, welch

from ridgedyn.config import INCH, load_config
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize

pytestmark = pytest.mark.slow


def _band(ds, lo=60.0, hi=500.0, t0=None):
    t = ds["time"].values
    t0 = ds.attrs["steady_from"] if t0 is None else t0
    p = ds["pressure"].values[t >= t0]
    fs = ds.attrs["sample_rate"]
    f, P = welch(p - p.mean(), fs=fs, nperseg=min(p.size, int(fs * 0.04)), detrend="linear")
    band = (f >= lo) & (f <= hi)
    power = np.trapezoid(P[band], f[band])
    pk, _ = find_peaks(P * band, height=0.1 * P[band].max())
    top = pk[np.argsort(P[pk])[::-1][:3]]
    return power, np.sort(f[top]), f, P


#: These are studies of the explicit solver (central difference: its step, its mesh, its mass scaling), recorded
#: as instantaneous samples, the way the documented numbers were measured (docs/convergence.md). Without the pin
#: they ran the default modal solver, which refuses the explicit solver's dt and mass-scaling keys.
EXPLICIT = {"dynamic.solver": "explicit", "dynamic.sampling": "instant"}

GRATING = {"surface.kind": "sine", "surface.amplitude": 1e-6, "surface.wavelength": 0.2e-3,
           "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.125,
           "loading.ramp_time": 3e-3, "scan.ramp_time": 2e-3, **EXPLICIT}


#: A grating at the ridge period (v / wavelength = 100.8 Hz): every ridge sees the same phase and each
#: flat summit spans half a wavelength, so the pressure proxy's line is a first-order, non-cancelling
#: signal. The default mesh puts 8 summit nodes per wavelength on it.
COHERENT = {**GRATING, "surface.wavelength": INCH / 64, "scan.velocity": 0.04}


def step_config():
    """The time-step study's configuration: 10 ridges over the coherent grating."""
    return load_config(preset="dynamic", overrides={**COHERENT, "geometry.n_ridges": 10})


def thesis_config():
    """The mass-scaling study's unscaled configuration: the thesis mesh over the coherent grating."""
    return load_config(preset="thesis", overrides={**COHERENT, "geometry.n_ridges": 10})


def mesh_configs(variant: dict):
    """The mesh study's ``(configuration, its uniform refinement)`` for one of :data:`MESH_VARIANTS`' overrides."""
    cfg = load_config(preset="dynamic", overrides=variant)
    return cfg, cfg.replace(**{"mesh.size": cfg.mesh.size / 2})


def test_time_step_convergence():
    """Stick-slip over a grating at dt and dt/2: statistics and the 60-500 Hz spectrum agree."""
    cfg = step_config()
    su = build_setup(cfg)
    a = run_dynamic(cfg, setup=su, progress=False)
    b = run_dynamic(cfg.replace(**{"dynamic.dt": su.dt / 2}), progress=False)
    sa, sb = summarize(a), summarize(b)
    pa, fa, *_ = _band(a)
    pb, fb, *_ = _band(b)
    print(f"\ndt {su.dt:.4g} vs {su.dt / 2:.4g}: normal force {sa['mean_normal_force']:.5g} / "
          f"{sb['mean_normal_force']:.5g} N, friction {sa['mean_friction_force']:.5g} / {sb['mean_friction_force']:.5g} N, "
          f"stick fraction {sa['stick_fraction']:.4f} / {sb['stick_fraction']:.4f}, band power {pa:.4g} / {pb:.4g}, "
          f"peaks {fa} / {fb} Hz")
    assert sb["mean_normal_force"] == pytest.approx(sa["mean_normal_force"], rel=0.01)
    assert sb["mean_friction_force"] == pytest.approx(sa["mean_friction_force"], rel=0.02)
    assert sb["stick_fraction"] == pytest.approx(sa["stick_fraction"], abs=0.05)
    assert pb == pytest.approx(pa, rel=0.10)
    assert fb[-1] == pytest.approx(fa[-1], rel=0.10)


#: (variant, documented change of the 60-500 Hz band power under one uniform refinement or None, band).
#: None: a mesh-converged configuration, |change| < band. A number: a configuration that is known not to
#: be mesh-converged in amplitude; the test asserts the documented change within the band, so an
#: improvement or a worsening both show (measured on x86-64, float64, at the configurations below).
MESH_VARIANTS = [
    # the default: flat-topped ridges in surface contact (measured: band power -7.4 %, peak unchanged)
    pytest.param({**COHERENT, "geometry.n_ridges": 20}, None, 0.10, id="default-trapezoid-coherent-grating"),
    # point contact at a sharp apex node: the local compliance grows as log(1/h) under refinement
    # (measured: band power -14.7 %, mean normal force -8.8 %, peak unchanged)
    pytest.param({**COHERENT, "geometry.n_ridges": 20, "geometry.ridge_profile": "triangle", "contact.nodes": "tips"},
                 -0.147, 0.04, id="sharp-apex-coherent-grating"),
    # point contact at a sharp apex node is not mesh-converged in amplitude (measured: -21 %, peak unchanged)
    pytest.param({**GRATING, "geometry.n_ridges": 20, "geometry.ridge_profile": "triangle", "contact.nodes": "tips"},
                 -0.21, 0.04, id="sharp-apex-contact"),
    pytest.param({**GRATING, "geometry.n_ridges": 10, "geometry.ridge_profile": "rounded"}, None, 0.10,
                 id="rounded-surface-contact"),
    # at the thesis's 20 ridges only 1-3 nodes of each 40 um fillet touch at this mesh size:
    # still nearly a point contact (measured: band power -18.1 %, peak unchanged)
    pytest.param({**GRATING, "geometry.n_ridges": 20, "geometry.ridge_profile": "rounded"}, -0.181, 0.04,
                 id="rounded-surface-contact-20-ridges"),
    # a grating of the summit's width: each summit integrates a whole wavelength, the first-order line
    # cancels and what is left is the node quadrature of that cancellation (measured: -22 %)
    pytest.param({**GRATING, "geometry.n_ridges": 20}, -0.22, 0.04, id="trapezoid-summit-cancelling-grating"),
]


@pytest.mark.parametrize("variant, documented, band", MESH_VARIANTS)
def test_mesh_convergence_of_the_band_of_interest(variant, documented, band):
    """Dynamic preset mesh vs one uniform refinement: peak frequencies within 10 %; the 60-500 Hz band
    power within 10 % where the configuration is mesh-converged, else its documented change within the band."""
    cfg, fine = mesh_configs(variant)
    a = run_dynamic(cfg, progress=False)
    b = run_dynamic(fine, progress=False)
    pa, fa, *_ = _band(a)
    pb, fb, *_ = _band(b)
    print(f"\nmesh {a.attrs['ndof']} vs {b.attrs['ndof']} dofs: band power {pa:.4g} / {pb:.4g} "
          f"({pb / pa - 1:+.1%}), peaks {fa} / {fb} Hz")
    for x, y in zip(fa, fb):
        assert y == pytest.approx(x, rel=0.10)
    if documented is None:
        assert pb == pytest.approx(pa, rel=band)
    else:
        assert pb / pa - 1 == pytest.approx(documented, abs=band)


@functools.lru_cache(maxsize=1)
def _thesis_mesh_reference():
    cfg = thesis_config()
    su = build_setup(cfg)
    ds = run_dynamic(cfg, setup=su, progress=False)
    return cfg, su.dt, _band(ds)[:2], summarize(ds)


@pytest.mark.parametrize("target, band_change, force_change", [
    # measured: 320 elements, +1.16 % mass, dt 0.180 -> 0.299 us; band power -1.7 %, normal force +0.2 %
    pytest.param(0.8e-6, (0.0, 0.10), (0.0, 0.01), id="0.8us"),
    # +2.9 % mass in the tip elements, which carry 6-20 % of the low modes' kinetic energy: band power
    # -11 %, mean normal force +5 % (the same at the unscaled dt). Asserted as documented, within bands.
    pytest.param(1.0e-6, (-0.11, 0.03), (0.05, 0.015), id="1us"),
])
def test_selective_mass_scaling_and_the_band_of_interest(target, band_change, force_change):
    """The thesis mesh (refined sharp tips, 0.18 us damped step) with and without selective mass scaling:
    peaks of the pressure proxy within 10 %; the relative change of the 60-500 Hz band power and of the
    mean normal force within ``(expected, band)`` each."""
    cfg, dt_a, (pa, fa), sa = _thesis_mesh_reference()
    scaled = cfg.replace(**{"dynamic.mass_scaling_dt": target})
    su_b = build_setup(scaled)
    b = run_dynamic(scaled, setup=su_b, progress=False)
    pb, fb, *_ = _band(b)
    sb = summarize(b)
    ms = su_b.mass_scaling
    print(f"\nthesis mesh, dt {dt_a:.4g} s vs mass-scaled to {target:g} s: dt {su_b.dt:.4g} s ({ms.n_scaled} "
          f"elements, +{ms.added_mass_fraction:.2%} mass): band power {pa:.4g} / {pb:.4g} ({pb / pa - 1:+.1%}), "
          f"peaks {fa} / {fb} Hz, normal force {sa['mean_normal_force']:.5g} / {sb['mean_normal_force']:.5g} N, "
          f"stick fraction {sa['stick_fraction']:.3f} / {sb['stick_fraction']:.3f}")
    assert su_b.dt > 1.5 * dt_a
    for x, y in zip(fa, fb):
        assert y == pytest.approx(x, rel=0.10)
    assert pb / pa - 1 == pytest.approx(band_change[0], abs=band_change[1])
    assert sb["mean_normal_force"] / sa["mean_normal_force"] - 1 == pytest.approx(force_change[0], abs=force_change[1])
