"""The modal contact solve's dense algebra: Gauss-Jordan, the zero-or-one-trip branch, and the carried
inverse kept equal to the Jacobian's inverse through blocks of Woodbury updates."""
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.physics.contact import SEPARATED, SLIP, STICK, FrictionLaw
from ridgedyn.solvers.modal import contact, dense, jacobian, woodbury


def test_gauss_jordan_solve_matches_lapack_and_pivots():
    rng = np.random.default_rng(0)
    A = rng.standard_normal((30, 30)) + 5 * np.eye(30)
    B = rng.standard_normal((30, 7))
    X = np.asarray(dense.gauss_jordan_solve(jnp.asarray(A), jnp.asarray(B)))
    assert np.abs(X - np.linalg.solve(A, B)).max() < 1e-12
    P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]])   # zero pivots without row exchanges
    assert np.abs(np.asarray(dense.inverse(jnp.asarray(P))) @ P - np.eye(3)).max() < 1e-15
    assert not np.isfinite(np.asarray(dense.inverse(jnp.zeros((3, 3))))).all()   # singular: not a plausible answer


def test_small_solve_matches_lapack_on_a_wide_right_hand_side_and_pivots():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((8, 8)) + 3 * np.eye(8)
    B = rng.standard_normal((8, 860))
    X = np.asarray(dense.small_solve(jnp.asarray(A), jnp.asarray(B)))
    assert np.abs(X - np.linalg.solve(A, B)).max() < 1e-14 * np.abs(X).max()   # measured 4.2e-16 (cond(A) 5)
    P = np.array([[0.0, 1.0], [1.0, 0.0]])   # a zero pivot without a row exchange
    assert np.array_equal(np.asarray(dense.small_solve(jnp.asarray(P), jnp.asarray(B[:2]))), B[1::-1])


def test_when_runs_the_branch_only_if_asked():
    x = (jnp.arange(3.0), jnp.asarray(2))
    y = dense.when(True, lambda c: (c[0] * 2, c[1] + 1), x)
    z = dense.when(False, lambda c: (c[0] * 2, c[1] + 1), x)
    assert np.allclose(y[0], [0, 2, 4]) and int(y[1]) == 3
    assert np.allclose(z[0], [0, 1, 2]) and int(z[1]) == 2


@pytest.mark.parametrize("prec,tol", [("double", 1e-13), ("single", 1e-5)])   # measured 1.2e-14, 1.7e-6
def test_fold_rows_is_the_inverse_of_the_changed_matrix(prec, tol):
    """One Woodbury block: the inverse of ``J0`` with rows ``idx`` changed by ``D`` (a zero row is a padded
    slot), in the carried inverse's precision."""
    rng = np.random.default_rng(3)
    m, r = 24, woodbury.MAX_RANK
    J0 = np.eye(m) + 0.2 * rng.standard_normal((m, m))
    idx = np.array([1, 4, 5, 9, 13, 17, 20, 0])
    D = 0.3 * rng.standard_normal((r, m))
    D[-1] = 0.0                                             # padding: row 0 does not change
    dtype = jnp.dtype(contact.INVERSE_DTYPES[prec])
    Ji = woodbury.fold_rows(jnp.asarray(np.linalg.inv(J0), dtype), jnp.asarray(D), jnp.asarray(idx))
    J1 = J0.copy()
    J1[idx[:-1]] += D[:-1]
    assert Ji.dtype == dtype
    assert np.abs(np.asarray(Ji, float) @ J1 - np.eye(m)).max() < tol


@pytest.mark.parametrize("prec,tol", [("double", 1e-12), ("single", 1e-5)])
def test_replacing_rows_inverts_the_carried_inverses_own_matrix_with_those_rows(prec, tol):
    """:func:`woodbury.replace_rows` with ``V = new_rows Ji - E^T`` is the exact inverse of ``Ji^-1`` with rows ``idx``
    replaced, also when ``Ji`` is not the inverse of the Jacobian it was meant for (here 1e-3 off): the replaced rows
    are the new ones exactly, the others those of ``Ji^-1``. A zero row of ``V`` is a padded block row."""
    rng = np.random.default_rng(5)
    m = 24
    J0 = np.eye(m) + 0.2 * rng.standard_normal((m, m))
    Ji0 = np.linalg.inv(J0) * (1 + 1e-3 * rng.standard_normal((m, m)))   # an inexact carried inverse
    idx = np.array([2, 3, 7, 11, 12, 18, 23, 0])
    new = J0[idx] + 0.3 * rng.standard_normal((idx.size, m))
    new[3] = np.eye(m)[idx[3]] - 0.4 * np.eye(m)[idx[4]]              # an identity-type row, e_t - slope e_n
    dtype = jnp.dtype(contact.INVERSE_DTYPES[prec])
    Jc = jnp.asarray(Ji0, dtype)
    V = (new @ np.asarray(Jc, float) - np.eye(m)[idx])
    V[-1] = 0.0                                                         # padding: row 0 is kept
    Ji = woodbury.replace_rows(Jc, jnp.asarray(V), jnp.asarray(idx))
    J1 = np.linalg.inv(np.asarray(Jc, float))
    J1[idx[:-1]] = new[:-1]
    assert Ji.dtype == dtype
    assert np.abs(np.asarray(Ji, float) @ J1 - np.eye(m)).max() < tol


def _chain(n, k=1e5, k0=1e3):
    """The flexibility (m/N) of ``n`` nodes in a chain of springs ``k`` (N/m), each held by ``k0``: a contact band whose
    tangential load spreads from where it is pulled, so that a slip front moves through a sticking patch."""
    K = np.diag(np.full(n, 2 * k + k0)) - k * (np.eye(n, k=1) + np.eye(n, k=-1))
    K[0, 0] -= k
    K[-1, -1] -= k
    return np.linalg.inv(K)


def test_the_release_cascade_gives_the_plain_iterations_answer_in_fewer_iterations(monkeypatch):
    """A chain of 60 sticking nodes pressed on a plane and pulled at one end by half its friction capacity:
    18 nodes must slip. With the release cascade (and the gathered Woodbury rows of the released nodes), forced on
    for this small solve, the iteration reaches the same forces, states and carried inverse as without, in fewer
    iterations (measured 4 against 6)."""
    n = 60
    Wc = _chain(n)
    W = jnp.asarray(np.block([[Wc, np.zeros((n, n))], [np.zeros((n, n)), Wc]]))
    X0, law, mu = jnp.linspace(0, 1e-3, n), FrictionLaw(mu_static=0.5, mu_kinetic=0.5), jnp.full(n, 0.5)
    uf0 = jnp.concatenate([jnp.zeros(n), jnp.full(n, 1e-6)])
    args = lambda uf: (W, uf, X0, jnp.zeros(n), X0, 0.0, 0.0, 0.0, lambda xi: 0.0 * xi, law, mu)   # noqa: E731
    ft, fn, _, _, state, *_, factor = contact.solve(*args(uf0), jnp.zeros(n), jnp.zeros(n), contact.initial_factor(W),
                                                    1e-13, 50)
    assert (np.asarray(state) == STICK).all()
    uf = uf0.at[:n].set(jnp.asarray(Wc[:, 0] * 0.5 * 0.5 * float(jnp.sum(fn))))
    out = {}
    for cascade in (True, False):
        monkeypatch.setattr(contact, "PRODUCT_BOUND_UNKNOWNS", 0 if cascade else 10 ** 9)
        out[cascade] = contact.solve(*args(uf), ft, fn, factor, 1e-13, 50)
    (a, b), scale = (out[True], out[False]), float(jnp.sum(fn))
    for r in (a, b):
        assert float(r[5]) < 1e-13 * scale and int(r[7]) == 0
    assert (np.asarray(a[4]) == SLIP).sum() == 18 and np.array_equal(np.asarray(a[4]), np.asarray(b[4]))
    assert int(a[6]) < int(b[6])
    assert np.abs(np.asarray(a[0] - b[0])).max() < 1e-12 * scale and np.abs(np.asarray(a[1] - b[1])).max() < 1e-12 * scale
    Ji, pat, slope = a[8]
    J = jacobian.jacobian_rows(W, 1 / jnp.diag(W)[:n], 1 / jnp.diag(W)[n:], jnp.arange(2 * n), pat[:n], pat[n:2 * n],
                              slope[:n], slope[n:])
    assert np.abs(np.asarray(Ji @ J) - np.eye(2 * n)).max() < 1e-9


def _problem(n, seed=1):
    rng = np.random.default_rng(seed)
    L = rng.standard_normal((2 * n, 2 * n)) / np.sqrt(2 * n)
    W = 1e-6 * (L @ L.T + 0.5 * np.eye(2 * n))             # SPD step operator (m/N)
    X0 = np.linspace(0.0, 1e-3, n)
    Y0 = np.zeros(n)
    u_free = np.concatenate([rng.uniform(-1e-7, 1e-7, n), rng.uniform(-1e-6, 2e-6, n)])   # some nodes penetrate
    return jnp.asarray(W), jnp.asarray(u_free), jnp.asarray(X0), jnp.asarray(Y0)


def _converged(n):
    """``solve``'s leading arguments for :func:`_problem` ``(n)`` on a sloped plane (Coulomb, mu 0.5 / 0.3),
    and the forces, contact states and carried factor of its converged solve from the all-separated start."""
    W, u_free, X0, Y0 = _problem(n)
    law = FrictionLaw(mu_static=0.5, mu_kinetic=0.3)
    height = lambda xi: 2e-3 * xi                          # noqa: E731
    args = (W, u_free, X0, Y0, X0, 0.0, 0.0, 0.0, height, law, jnp.full(n, 0.5))
    ft, fn, _, _, state, *_, factor = contact.solve(*args, jnp.zeros(n), jnp.zeros(n), contact.initial_factor(W),
                                                    1e-13, 50)
    return args, ft, fn, state, factor


@pytest.mark.parametrize("large", [False, True])
@pytest.mark.parametrize("n", [5, 20])
def test_carried_inverse_is_the_final_jacobians_inverse_after_block_updates(n, large, monkeypatch):
    """From the all-separated start, more rows change than one Woodbury block holds (n = 20: 2n = 40
    rows); the carried inverse must still be the inverse of the Jacobian of the final pattern and
    slopes, and the answer must solve the contact conditions; also with the large solve's release cascade and
    gathered rows (``large``)."""
    monkeypatch.setattr(contact, "PRODUCT_BOUND_UNKNOWNS", 0 if large else 10 ** 9)
    W, u_free, X0, Y0 = _problem(n)
    law = FrictionLaw(mu_static=0.5, mu_kinetic=0.3)
    height = lambda xi: 2e-3 * xi                          # noqa: E731  (a sloped plane: the slope term is exercised)
    ft, fn, ux, uy, state, resid, iters, n_lu, (Ji, pat, slope) = contact.solve(
        W, u_free, X0, Y0, X0, 0.0, 0.0, 0.0, height, law, jnp.full(n, 0.5), jnp.zeros(n), jnp.zeros(n),
        contact.initial_factor(W), 1e-12, 50)
    state = np.asarray(state)
    assert (state != SEPARATED).sum() >= n // 3 and float(resid) < 1e-12 * float(jnp.sum(fn))
    assert n < 10 or (state != SEPARATED).sum() + (state == STICK).sum() > 2 * woodbury.MAX_RANK   # several blocks
    J = jacobian.jacobian_rows(W, 1 / jnp.diag(W)[:n], 1 / jnp.diag(W)[n:], jnp.arange(2 * n), pat[:n], pat[n:2 * n],
                              slope[:n], slope[n:])
    assert np.abs(np.asarray(Ji @ J) - np.eye(2 * n)).max() < 1e-9
    assert np.array_equal(np.asarray(pat[:n]), state == STICK) and np.array_equal(np.asarray(pat[n:2 * n]), state != SEPARATED)
    gap = -height(X0 + ux) - (Y0 + uy)
    assert float(jnp.min(gap)) > -1e-15 and float(jnp.max(jnp.abs(jnp.where(fn > 0, gap, 0.0)))) < 1e-15
    assert np.all(np.abs(np.asarray(ft)) <= 0.5 * np.asarray(fn) * (1 + 1e-12) + 1e-18)


def test_an_inexact_carried_inverse_costs_iterations_not_accuracy():
    """A carried inverse off by 5e-4 (inside the Woodbury acceptance forcing term) is used as it is: the
    Newton iteration, whose residual is exact, converges to the same forces with more iterations and no
    fresh inversion."""
    n = 20
    args, ft, fn, _, (Ji, pat, slope) = _converged(n)
    start = (ft * (1 + 1e-3), fn * (1 - 1e-3))              # the same pattern: no row changes, no check
    ft1, fn1, _, _, _, resid1, it1, lu1, _ = contact.solve(*args, *start, (Ji, pat, slope), 1e-13, 50)
    ft2, fn2, _, _, _, resid2, it2, lu2, _ = contact.solve(*args, *start, (Ji * (1 + 5e-4), pat, slope), 1e-13, 50)
    assert int(lu1) == int(lu2) == 0 and int(it2) > int(it1)
    assert float(resid2) < 1e-13 * float(jnp.sum(fn))
    assert np.abs(np.asarray(fn2 - fn1)).max() < 1e-12 * float(jnp.sum(fn)) and np.abs(np.asarray(ft2 - ft1)).max() < 1e-12 * float(jnp.sum(fn))


@pytest.mark.parametrize("n", [5, 20])
def test_a_single_precision_inverse_gives_the_double_precision_answer(n):
    """``dynamic.modal_inverse = "single"`` carries the inverse in float32: it stays float32 through the block
    updates and fresh inversions, and the forces are those of the float64 inverse to the tolerance (the
    residual is evaluated in double precision), at the price of iterations."""
    W, u_free, X0, Y0 = _problem(n)
    law = FrictionLaw(mu_static=0.5, mu_kinetic=0.3)
    height = lambda xi: 2e-3 * xi                          # noqa: E731
    args = (W, u_free, X0, Y0, X0, 0.0, 0.0, 0.0, height, law, jnp.full(n, 0.5), jnp.zeros(n), jnp.zeros(n))
    out = {}
    for prec in ("double", "single"):
        dtype = jnp.dtype(contact.INVERSE_DTYPES[prec])
        ft, fn, _, _, state, resid, iters, n_lu, (Ji, _, _) = contact.solve(
            *args, contact.initial_factor(W, dtype), 1e-13, 50)
        assert Ji.dtype == dtype and ft.dtype == fn.dtype == jnp.float64
        assert float(resid) < 1e-13 * float(jnp.sum(fn))
        out[prec] = (np.asarray(ft), np.asarray(fn), np.asarray(state), int(iters))
    (ft64, fn64, s64, it64), (ft32, fn32, s32, it32) = out["double"], out["single"]
    scale = fn64.sum()
    assert np.array_equal(s64, s32) and (s64 != SEPARATED).sum() >= n // 3
    assert np.abs(fn32 - fn64).max() < 2e-13 * scale and np.abs(ft32 - ft64).max() < 2e-13 * scale
    assert it32 >= it64


def test_the_predictor_gives_the_plain_iterations_answer_and_solves_a_kept_pattern_in_one_step(monkeypatch):
    """A step that keeps every node's state (after a converged step, the free motion scaled by 1 % and the
    surface moved by 10 nm): the predictor, a Newton step on the carried pattern's branch of ``R`` with the
    carried inverse, solves it in that one step (the branch is linear for Coulomb on a linear profile, the
    inverse exact in double precision). The plain iteration, whose first pattern is the one the previous
    forces give under the new motion, misclassifies nodes: it takes two, or one when its release cascade
    releases them on the linear model. All give the same forces."""
    n = 20
    args, ft, fn, state, factor = _converged(n)
    # the next step: free motion 1.01 times the last, the surface moved by dshift = 10 nm
    step = (args[0], args[1] * 1.01, *args[2:7], 1e-8, *args[8:])
    assert (np.asarray(state) == STICK).sum() >= 5 and (np.asarray(state) != SEPARATED).sum() >= n // 3
    out = {}
    for on, cascade in ((True, True), (False, False), (False, True)):
        monkeypatch.setattr(contact, "PREDICTOR", on)
        monkeypatch.setattr(contact, "PRODUCT_BOUND_UNKNOWNS", 0 if cascade else 10 ** 9)   # this small solve too
        r = contact.solve(*step, ft, fn, factor, 1e-13, 50)
        assert float(r[5]) < 1e-13 * float(jnp.sum(r[1]))
        assert np.array_equal(np.asarray(r[4]), np.asarray(state))
        out[on, cascade] = r
    iters = {k: int(r[6]) for k, r in out.items()}
    assert iters == {(True, True): 1, (False, False): 2, (False, True): 1}
    ft1, fn1 = out[True, True][:2]
    scale = float(jnp.sum(fn1))
    for ft0, fn0, *_ in (out[False, False], out[False, True]):
        assert np.abs(np.asarray(fn1 - fn0)).max() < 1e-13 * scale and np.abs(np.asarray(ft1 - ft0)).max() < 1e-13 * scale


def test_an_inverse_that_fails_the_update_check_is_refined_not_inverted_again(monkeypatch):
    """A carried inverse 1 % off (ten times the Woodbury acceptance forcing term) with rows to fold in: with
    iterative refinement the Newton steps pass the check with the same inverse and no fresh inversion is
    made; without it the Jacobian is inverted afresh. Both give the same forces to the tolerance."""
    n = 20
    args, ft, fn, _, (Ji, pat, slope) = _converged(n)
    monkeypatch.setattr(contact, "PREDICTOR", False)   # which would step on the carried pattern, changing no rows
    out = {}
    for steps in (0, 2):
        monkeypatch.setattr(contact, "REFINE_STEPS", steps)
        # from no force, so that the pattern's rows are folded out and in again through the inaccurate inverse
        r = contact.solve(*args, jnp.zeros(n), jnp.zeros(n), (Ji * 1.01, pat, slope), 1e-13, 50)
        assert float(r[5]) < 1e-13 * float(jnp.sum(r[1]))
        out[steps] = r
    (ft0, fn0, *_, it0, lu0, _), (ft2, fn2, *_, it2, lu2, _) = out[0], out[2]
    assert int(lu0) >= 1 and int(lu2) == 0
    scale = float(jnp.sum(fn))
    assert np.abs(np.asarray(fn2 - fn0)).max() < 1e-12 * scale and np.abs(np.asarray(ft2 - ft0)).max() < 1e-12 * scale
    assert np.abs(np.asarray(fn2 - fn)).max() < 1e-12 * scale


def test_a_surface_slope_change_within_the_tolerance_keeps_the_carried_rows(monkeypatch):
    """The surface slope enters a touching node's normal Jacobian row. A change below ``SURFACE_SLOPE_ATOL``
    (absolute) leaves the carried slope, hence the row and the inverse, as it was, and the iteration (exact in
    its residual) still converges to the fresh solve's forces; a larger change refreshes it. Here the slope
    moves from 2e-3 by 0.4 and 3 times a tolerance of 1e-3 (a relative test would refresh both)."""
    n = 20
    monkeypatch.setattr(contact, "SURFACE_SLOPE_ATOL", 1e-3)
    args, ft, fn, state, factor = _converged(n)             # the plane of slope 2e-3
    W, xc = args[0], 0.5e-3
    for dslope, kept in ((4e-4, True), (3e-3, False)):
        k = 2e-3 + dslope
        height = lambda xi, k=k: 2e-3 * xc + k * (xi - xc)    # noqa: E731  (tilted about the band's middle)
        step = (*args[:8], height, *args[9:])
        r = contact.solve(*step, ft, fn, factor, 1e-13, 50)
        fresh = contact.solve(*step, jnp.zeros(n), jnp.zeros(n), contact.initial_factor(W), 1e-13, 50)
        scale = float(jnp.sum(fresh[1]))
        assert float(r[5]) < 1e-13 * float(jnp.sum(r[1]))
        assert np.abs(np.asarray(r[1] - fresh[1])).max() < 1e-12 * scale
        assert np.abs(np.asarray(r[0] - fresh[0])).max() < 1e-12 * scale
        both = (np.asarray(state) != SEPARATED) & (np.asarray(r[4]) != SEPARATED)
        assert both.sum() >= n // 4
        carried = np.asarray(r[8][2])[n:][both]
        np.testing.assert_array_equal(carried, 2e-3 if kept else k)
