"""Coulomb's law in the surface's frame (contact.frame = 'surface'): the corrector against what it cannot fake.

A node pressed straight onto a plane of slope ``g`` sticks when ``|g| <= mu`` and slides otherwise, with its force
on the friction cone's edge, ``|F.t| = mu F.n``; on a flat surface it is the small-slope corrector to the bit; a
node dragged along a plane sits on the cone in the plane's own frame, not in the level one.
"""
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.config import ConfigError, load_config
from ridgedyn.physics.contact import SLIP, STICK, FrictionLaw, correct, correct_surface_frame
from ridgedyn.physics.preflight import check_dynamic
from ridgedyn.physics.surfaces import Surface, flat, sine

DT = 1e-6
M = 1e-9


def _plane(g):
    """A plane whose lower face rises at ``dy/dx = g``: ``z(xi) = -g xi`` on a fine table over +-1 mm."""
    x = np.linspace(-1e-3, 1e-3, 2001)
    return Surface(float(x[0]), float(x[1] - x[0]), jnp.asarray(-g * x), False)


def _corr(law, surf, x_pred, y_pred, x_prev, dshift=0.0, prev=STICK, fn=correct):
    a = lambda v: jnp.atleast_1d(jnp.asarray(v, dtype=jnp.float64))  # noqa: E731
    n = a(x_pred).shape[0]
    out = fn(a(x_pred), a(y_pred), a(x_prev), jnp.full(n, M), jnp.full(n, M), DT, 0.0, 0.0, dshift, surf.height,
             law, jnp.full(n, prev, jnp.int32), jnp.zeros(n))
    return [np.asarray(o)[0] for o in out]


def _frame_forces(fx, fn, g):
    """``(T, N)``: the force ``(fx, -fn)`` on the surface's tangent ``(1, g)/c`` and inward normal ``(g, -1)/c``."""
    c = np.hypot(1.0, g)
    return (fx - g * fn) / c, (g * fx + fn) / c


@pytest.mark.parametrize("g", [0.05, 0.25, -0.25])
def test_a_node_pressed_onto_a_plane_sticks_below_the_friction_angle_and_slides_above(g):
    pen = 1e-9
    mu = 0.5 * abs(g)                                      # |g| > mu: the cone does not hold it
    plane = _plane(g)
    x, y, fn, ft, state, _ = _corr(FrictionLaw(mu, mu, frame="surface"), plane, 0.0, pen, 0.0)
    assert state == SLIP
    T, N = _frame_forces(ft, fn, g)
    assert N > 0 and abs(T) == pytest.approx(mu * N, rel=1e-9)
    assert y == pytest.approx(-float(plane.height(x)), rel=1e-12)   # on the plane
    assert np.sign(x) == np.sign(g)                        # driven along the normal's x share, g Fn / c
    mu = 1.5 * abs(g)                                      # |g| <= mu: it sticks where it touched
    x, y, fn, ft, state, _ = _corr(FrictionLaw(mu, mu, frame="surface"), _plane(g), 0.0, pen, 0.0)
    assert state == STICK and x == 0.0 and ft == 0.0
    T, N = _frame_forces(ft, fn, g)
    assert abs(T) <= mu * N


def test_the_small_slope_law_never_lets_a_pressed_node_slide():
    """The contrast the frame exists for: along -y the press has no tangential share, whatever the slope."""
    x, y, fn, ft, state, _ = _corr(FrictionLaw(0.2, 0.2), _plane(0.25), 0.0, 1e-9, 0.0)
    assert state == STICK and x == 0.0


@pytest.mark.parametrize("m", [1.0, 0.6])
def test_a_dragged_node_sits_on_the_cone_in_the_planes_frame(m):
    g, mu = 0.08, 0.3
    law = FrictionLaw(mu, mu, pressure_exponent=m, reference_force=1e-6, frame="surface")
    plane = _plane(g)
    x, y, fn, ft, state, _ = _corr(law, plane, 0.0, 2e-9, 0.0, dshift=1e-6)   # the surface drags it far
    assert state == SLIP
    T, N = _frame_forces(ft, fn, g)
    assert T > 0 and T == pytest.approx(mu * float(law.load_term(N)), rel=1e-9)
    assert y == pytest.approx(-float(plane.height(x)), rel=1e-12)


def test_on_a_flat_surface_it_is_the_small_slope_corrector():
    rng = np.random.default_rng(3)
    n = 64
    xp = rng.uniform(-1e-4, 1e-4, n)
    args = (jnp.asarray(xp + rng.normal(0, 3e-9, n)), jnp.asarray(rng.normal(0, 2e-9, n)), jnp.asarray(xp),
            jnp.full(n, M), jnp.full(n, 1.3 * M), DT, 0.0, 0.0, 2e-9, flat().height)
    prev = jnp.asarray(rng.integers(0, 3, n), jnp.int32)
    rate = jnp.asarray(rng.uniform(0, 1e-2, n))
    a = correct(*args, FrictionLaw(0.4, 0.25, 1e-3), prev, rate)
    b = correct(*args, FrictionLaw(0.4, 0.25, 1e-3, frame="surface"), prev, rate)
    for u, v in zip(a, b):
        np.testing.assert_array_equal(np.asarray(u), np.asarray(v))


def test_on_a_sine_both_frames_put_every_touching_node_on_the_surface():
    surf = sine(2e-6, 2e-4)
    rng = np.random.default_rng(5)
    n = 200
    xp = np.linspace(-1e-4, 1e-4, n)
    x, y, fn, *_ = correct_surface_frame(
        jnp.asarray(xp + rng.normal(0, 1e-9, n)), jnp.asarray(rng.normal(0, 3e-6, n)), jnp.asarray(xp),
        jnp.full(n, M), jnp.full(n, M), DT, 0.0, 0.0, 5e-9, surf.height, FrictionLaw(0.3, 0.3, frame="surface"),
        jnp.full(n, STICK, jnp.int32), jnp.zeros(n))
    on = np.asarray(fn) > 0
    assert on.sum() > 20
    np.testing.assert_allclose(np.asarray(y)[on], -np.asarray(surf.height(x))[on], rtol=0, atol=1e-18)


def test_the_frame_is_a_known_one():
    with pytest.raises(ValueError, match="frame must be one of"):
        FrictionLaw(0.2, 0.2, frame="tilted")


def test_a_wedging_friction_is_refused():
    cfg = load_config(preset="dynamic", overrides={
        "contact.frame": "surface", "dynamic.solver": "explicit", "surface.kind": "sine", "surface.amplitude": 1e-5,
        "surface.wavelength": 2e-4, "friction.mu_static": 2.0, "friction.mu_kinetic": 2.0})
    with pytest.raises(ConfigError, match=r"friction.mu_static must be in \(0, 1.59"):
        check_dynamic(cfg)


def test_a_run_in_the_surface_frame_keeps_its_energy_books():
    """Sliding on a 200 um, 2 um grating (slope 0.063): the balance closes to round-off (measured 2.8e-14 at worst)
    and, with the normal force's work along the tilted slip booked as sliding, the friction dissipation never
    decreases (measured -5e-17 of its total at worst: round-off)."""
    import warnings

    from ridgedyn.solvers.run import run_dynamic, summarize

    cfg = load_config(preset="dynamic", overrides={
        "dynamic.solver": "explicit", "geometry.n_ridges": 4, "surface.kind": "sine", "surface.wavelength": 2e-4,
        "surface.amplitude": 2e-6, "scan.velocity": 0.05, "dynamic.duration": 0.012, "contact.frame": "surface",
        "output.figures": False})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the 200 um grating spans 4 node spacings: resolution, not this test's
        s = summarize(run_dynamic(cfg, progress=False))
    assert s["max_energy_balance_error"] < 1e-12
    assert s["min_friction_dissipation_increment"] >= -1e-15 * s["friction_dissipated"]
    assert s["friction_dissipated"] > 0 and s["max_penetration"] == 0.0


def test_in_the_surface_frame_a_steep_grating_is_not_warned_and_a_friction_spectrum_is_not_checked():
    """The SurfaceSlopeWarning and the SmallSlopeForceWarning say what the small-slope law leaves out; the surface frame
    leaves it in. The refusal above 0.5 holds in both frames."""
    import warnings

    from ridgedyn.apps.slope_share import normal_share
    from ridgedyn.config import SurfaceConfig
    from ridgedyn.physics.surfaces import SurfaceSlopeWarning, check_slope, make_surface

    steep = SurfaceConfig(kind="sine", amplitude=1e-6, wavelength=5e-5)   # slope 0.126
    with pytest.warns(SurfaceSlopeWarning):
        check_slope(steep, make_surface(steep))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SurfaceSlopeWarning)
        assert check_slope(steep, make_surface(steep), "surface") == pytest.approx(0.1257, rel=1e-3)
    too = SurfaceConfig(kind="sine", amplitude=5e-6, wavelength=5e-5)
    with pytest.raises(ConfigError, match=r"surface\.amplitude must be in \[0, .*the contact gap is measured along y"):
        check_slope(too, make_surface(too), "surface")
    cfg = load_config(preset="fingertip_section", overrides={"contact.frame": "surface", "dynamic.solver": "explicit"})
    assert cfg.surface.kind != "flat" and normal_share({}, cfg) is None
