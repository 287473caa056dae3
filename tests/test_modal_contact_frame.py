"""The modal contact solve with Coulomb's law in the surface's frame (contact.frame = 'surface').

On a sloped plane its answer must meet the law on the plane's own tangent and normal, its carried inverse must be
the inverse of the final Jacobian of the surface-frame rows, and on a flat surface it must be the small-slope solve.
"""
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.physics.contact import SEPARATED, SLIP, STICK, FrictionLaw
from ridgedyn.solvers.modal import contact, jacobian

G = 0.1   # the plane's slope |dz/dx|: steep enough that the frames differ by 10 % of Fn


def _problem(n, seed=1):
    rng = np.random.default_rng(seed)
    L = rng.standard_normal((2 * n, 2 * n)) / np.sqrt(2 * n)
    W = 1e-6 * (L @ L.T + 0.5 * np.eye(2 * n))             # SPD step operator (m/N)
    X0 = np.linspace(0.0, 1e-5, n)                         # the plane rises 1 um across them
    u_free = np.concatenate([rng.uniform(-1e-7, 1e-7, n), rng.uniform(-1e-6, 2e-6, n)])   # some nodes penetrate
    return jnp.asarray(W), jnp.asarray(u_free), jnp.asarray(X0), jnp.zeros(n)


def _solve(n, frame, height, large, monkeypatch, dshift=0.0, mu=(0.5, 0.3)):
    monkeypatch.setattr(contact, "PRODUCT_BOUND_UNKNOWNS", 0 if large else 10 ** 9)
    W, u_free, X0, Y0 = _problem(n)
    law = FrictionLaw(mu_static=mu[0], mu_kinetic=mu[1], frame=frame)
    out = contact.solve(W, u_free, X0, Y0, X0, 0.0, 0.0, dshift, height, law, jnp.full(n, mu[0]), jnp.zeros(n),
                        jnp.zeros(n), contact.initial_factor(W), 1e-13, 60)
    return W, X0, Y0, out


@pytest.mark.parametrize("large", [False, True])
@pytest.mark.parametrize("n", [6, 24])
def test_the_answer_meets_coulombs_law_on_the_planes_tangent_and_normal(n, large, monkeypatch):
    height = lambda xi: -G * xi                            # noqa: E731  (the lower face rises at dy/dx = G)
    W, X0, Y0, (ft, fn, ux, uy, state, resid, iters, n_lu, (Ji, pat, slope)) = _solve(
        n, "surface", height, large, monkeypatch, dshift=2e-7)
    ft, fn, state = np.asarray(ft), np.asarray(fn), np.asarray(state)
    c = np.hypot(1.0, G)
    T, N = (ft - G * fn) / c, (G * ft + fn) / c
    on = state != SEPARATED
    assert on.sum() >= n // 3 and (state == SLIP).sum() >= 1 and float(resid) < 1e-13 * fn.sum()
    scale = fn.sum()
    assert np.all(N[on] > 0) and np.all(np.abs(T[on]) <= 0.5 * N[on] + 1e-12 * scale)
    slip = state == SLIP
    np.testing.assert_allclose(np.abs(T[slip]), 0.5 * N[slip], rtol=0, atol=1e-12 * scale)
    gap = -np.asarray(height(X0 + ux)) - np.asarray(Y0 + uy)
    assert gap.min() > -1e-15 and np.abs(gap[on]).max() < 1e-15
    assert np.all(ft[~on] == 0) and np.all(fn[~on] == 0)
    # the carried inverse is that of the final pattern's surface-frame Jacobian
    J = jacobian.jacobian_rows(W, 1 / jnp.diag(W)[:n], 1 / jnp.diag(W)[n:], jnp.arange(2 * n), pat[:n], pat[n:2 * n],
                               slope[:n], slope[n:], tilt=True)
    assert np.abs(np.asarray(Ji @ J) - np.eye(2 * n)).max() < 1e-9


def test_the_small_slope_answer_breaks_the_law_the_surface_frame_meets(monkeypatch):
    """The contrast: on the same plane the small-slope solve's forces, read in the plane's frame, leave the cone."""
    height = lambda xi: -G * xi                            # noqa: E731
    *_, (ft, fn, _, _, state, *_) = _solve(24, "small_slope", height, False, monkeypatch, dshift=2e-7)
    ft, fn, slip = np.asarray(ft), np.asarray(fn), np.asarray(state) == SLIP
    c = np.hypot(1.0, G)
    T, N = (ft - G * fn) / c, (G * ft + fn) / c
    assert np.max(np.abs(np.abs(T[slip]) / N[slip] - 0.5)) > 0.05


@pytest.mark.parametrize("large", [False, True])
def test_on_a_flat_surface_it_is_the_small_slope_solve(large, monkeypatch):
    flat = lambda xi: 0.0 * xi                             # noqa: E731
    a = _solve(20, "small_slope", flat, large, monkeypatch, dshift=2e-7)[3]
    b = _solve(20, "surface", flat, large, monkeypatch, dshift=2e-7)[3]
    for u, v in zip(a[:5], b[:5]):
        np.testing.assert_allclose(np.asarray(v), np.asarray(u), rtol=1e-13, atol=1e-22)
    assert np.array_equal(np.asarray(a[4]), np.asarray(b[4])) and (np.asarray(b[4]) == STICK).sum() >= 1
