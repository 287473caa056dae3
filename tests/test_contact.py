"""Kinematic contact corrector: exact non-penetration, exact stick, Coulomb limit, non-negative dissipation."""
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ridgedyn.physics.contact import SEPARATED, SLIP, STICK, FrictionLaw, correct
from ridgedyn.physics.surfaces import flat, sine

DT = 1e-6
M = 1e-9


def _run(x_pred, y_pred, x_prev, law, surf=None, level=0.0, shift=0.0, dshift=0.0, prev=STICK, rate=0.0):
    surf = surf or flat()
    a = lambda v: jnp.atleast_1d(jnp.asarray(v, dtype=jnp.float64))  # noqa: E731
    n = a(x_pred).shape[0]
    out = correct(a(x_pred), a(y_pred), a(x_prev), jnp.full(n, M), jnp.full(n, M), DT, level, shift, dshift,
                  surf.height, law, jnp.full(n, prev, jnp.int32), jnp.full(n, rate))
    return [np.asarray(o) for o in out]


LAW = FrictionLaw(0.4, 0.2)


def _ftz(v):
    """XLA on CPU flushes subnormal results to zero (|v| < 2.2e-308 m): compare against that."""
    return 0.0 if abs(v) < np.finfo(float).tiny else v


def _floats(lo, hi):
    """Inputs in [lo, hi] without subnormals (XLA treats subnormal inputs as zero)."""
    return st.floats(lo, hi, allow_subnormal=False)


def test_separated_node_is_untouched():
    x, y, fn, ft, s, _ = _run(1.0, -1e-9, 1.0, LAW)
    assert (x[0], y[0], fn[0], ft[0], s[0]) == (1.0, -1e-9, 0.0, 0.0, SEPARATED)


def test_penetrating_node_lands_on_surface_with_the_needed_force():
    pen = 2e-9
    x, y, fn, ft, s, _ = _run(0.0, pen, 0.0, LAW)
    assert y[0] == 0.0 and s[0] == STICK
    assert fn[0] == pytest.approx(M * pen / DT**2, rel=1e-12)


def test_stick_moves_exactly_with_the_surface():
    ds = 3.3e-8
    x_prev = 1.234e-3
    x, y, fn, ft, s, rate = _run(x_prev + 1e-10, 1e-7, x_prev, LAW, dshift=ds)
    assert s[0] == STICK
    assert x[0] == x_prev + ds                    # bit-exact
    assert abs(ft[0]) <= 0.4 * fn[0]


def test_slip_caps_force_at_kinetic_limit_and_weakening():
    ds = 1e-6   # far beyond what mu*Fn can drag in one step
    x, y, fn, ft, s, rate = _run(0.0, 1e-9, 0.0, LAW, dshift=ds, prev=SLIP, rate=0.0)
    assert s[0] == SLIP and ft[0] == pytest.approx(0.2 * fn[0], rel=1e-12)
    x, y, fn, ft, s, rate = _run(0.0, 1e-9, 0.0, LAW, dshift=ds, prev=STICK)
    assert s[0] == SLIP and ft[0] == pytest.approx(0.4 * fn[0], rel=1e-12)    # breaking away: static limit
    weak = FrictionLaw(0.4, 0.2, weakening_velocity=0.01)
    for v in (0.0, 0.01, 1.0):
        x, y, fn, ft, s, rate = _run(0.0, 1e-9, 0.0, weak, dshift=ds, prev=SLIP, rate=v)
        assert ft[0] == pytest.approx((0.2 + 0.2 * np.exp(-v / 0.01)) * fn[0], rel=1e-12)
    sub = FrictionLaw(0.4, 0.2, pressure_exponent=0.5, reference_force=1e-3)
    x, y, fn, ft, s, rate = _run(0.0, 1e-9, 0.0, sub, dshift=ds, prev=SLIP)
    assert ft[0] == pytest.approx(0.2 * 1e-3 * np.sqrt(fn[0] / 1e-3), rel=1e-12)


@settings(max_examples=300, deadline=None)
@given(xp=_floats(-2e-3, 2e-3), dy=_floats(-5e-8, 5e-8), dx=_floats(-5e-8, 5e-8),
       ds=_floats(-5e-8, 5e-8), level=_floats(-2e-6, 2e-6), shift=_floats(-1e-3, 1e-3),
       prev=st.sampled_from([SEPARATED, STICK, SLIP]), rate=_floats(0, 0.1))
def test_invariants_on_a_sine_surface(xp, dy, dx, ds, level, shift, prev, rate):
    surf = sine(1e-6, 0.4e-3)
    law = FrictionLaw(0.5, 0.3, weakening_velocity=0.01)
    y_prev = level - float(surf.height_np([xp - shift + ds])[0])
    x, y, fn, ft, s, r = _run(xp + dx, y_prev + dy, xp, law, surf, level, shift, ds, prev, rate)
    ys = level - surf.height_np(x - shift)
    assert y[0] <= ys[0] + 1e-18                        # never inside the surface
    assert fn[0] >= 0
    assert abs(ft[0]) <= 0.5 * fn[0] * (1 + 1e-12)        # Coulomb cone (static is the largest)
    assert -ft[0] * (x[0] - xp - ds) >= -abs(ft[0]) * 4e-16 * (abs(xp) + abs(ds) + 1e-12)  # never feeds energy
    if s[0] == STICK:
        assert x[0] == _ftz(xp + ds)
    if s[0] == SEPARATED:
        assert fn[0] == 0 and ft[0] == 0 and x[0] == _ftz(xp + dx)
