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


def test_on_slots_a_sliding_bump_gets_the_solve_over_every_candidate():
    """A bump (steepest slope 0.034) sliding along 40 nodes in 12 steps on 12 slots, in the surface's frame: the
    admitted and evicted slots carry the rotated identity rows of their nodes, so every step's forces are those of
    the solve over every candidate and the carried inverse stays the inverse of the slots' surface-frame Jacobian."""
    import equinox as eqx

    from ridgedyn.solvers.modal import slots
    from test_modal_contact import _problem as problem

    n, M = 40, 12
    law = FrictionLaw(mu_static=0.5, mu_kinetic=0.3, frame="surface")
    full_solve, slot_solve = eqx.filter_jit(contact.solve), eqx.filter_jit(slots.solve)
    W, _, X0, Y0 = problem(n, seed=4)
    height = lambda xi: 4e-6 * jnp.exp(-(xi / 0.1e-3) ** 2)           # noqa: E731  (m)
    fa, fb = contact.initial_factor(W), slots.initial_factor(n, M)
    za = zb = (jnp.zeros(n), jnp.zeros(n))
    xa = xb = X0
    slipping = 0
    for s in np.linspace(0.2e-3, 0.8e-3, 12):
        tail = (3.5e-6, s, 0.05e-3, height, law, jnp.full(n, 0.5))
        a = full_solve(W, jnp.zeros(2 * n), X0, Y0, xa, *tail, *za, fa, 1e-13, 50)
        b = slot_solve(W, jnp.zeros(2 * n), X0, Y0, xb, *tail, *zb, fb, 1e-13, 50)
        fa, fb, za, zb = a[8], b[8], a[:2], b[:2]
        xa, xb = X0 + a[2], X0 + b[2]
        scale = float(jnp.max(a[1]))
        assert float(jnp.max(jnp.abs(a[0] - b[0]))) < 1e-11 * scale and float(jnp.max(jnp.abs(a[1] - b[1]))) < 1e-11 * scale
        assert bool(jnp.all(a[4] == b[4])) and 0 < int(jnp.sum(a[4] != SEPARATED)) <= M
        slipping += int(jnp.sum(a[4] == SLIP))
    assert slipping > 10
    Ji, pat, slope, slot, Wpp, _ = fb
    J = jacobian.jacobian_rows(Wpp, *jacobian.row_scales(Wpp), jnp.arange(2 * M), pat[:M], pat[M:2 * M], slope[:M],
                               slope[M:], tilt=True)
    assert float(jnp.max(jnp.abs(Ji @ J - jnp.eye(2 * M)))) < 1e-12


def test_a_sliding_run_matches_the_explicit_solver_in_the_surface_frame():
    """The `dynamic` preset's random surface with mu = 0.05, every node sliding (30 ms): measured modal / explicit
    60-500 Hz power 0.999 for the friction force and the pressure, means equal to 1e-4, and in both solvers the
    friction force's band 3.73x the small-slope law's."""
    import sys
    import warnings
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import study_slope_contact as study
    from ridgedyn.config import load_config
    from ridgedyn.solvers.run import run_dynamic

    def metrics(solver, frame):
        cfg = load_config(preset="dynamic", overrides={**study.CASES[1][2], "dynamic.solver": solver,
                                                       "contact.frame": frame, "output.figures": False})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run_dynamic(cfg, progress=False)
        t = ds["time"].values
        sel = t >= cfg.spectrum.start_time
        fs = 1.0 / (t[1] - t[0])
        return {k: (float(ds[k].values[sel].mean()), study.band(ds[k].values[sel], fs)) for k in ("pressure", "friction_force")}

    e, m, m0 = metrics("explicit", "surface"), metrics("modal", "surface"), metrics("modal", "small_slope")
    for k in ("pressure", "friction_force"):
        assert m[k][1] / e[k][1] == pytest.approx(1.0, abs=0.02)
        assert m[k][0] / e[k][0] == pytest.approx(1.0, abs=1e-3)
    assert m["friction_force"][1] / m0["friction_force"][1] > 3.0
