"""Tip system: condensed == full, spring -> constraint, relations exact, rigid patches, symmetry."""
import numpy as np
import pytest

from ridgedyn.config import Config, load_config
from ridgedyn.fem.model import build_model
from quasistatic import build_tip_system, patch_transformation, run_stepping, tip_indentation, friction_rule
from quasistatic.tipsystem import FREE, HELD, RELATION, TipSystem

SMALL = {"geometry.n_ridges": 6, "mesh.tip_refinement": 0}


@pytest.fixture(scope="module")
def small():
    cfg = Config().replace(**SMALL)
    return cfg, build_model(cfg)


@pytest.fixture(scope="module")
def small_patch():
    cfg = load_config(preset="converged", overrides={**SMALL, "mesh.tip_refinement": 2, "contact.patch_halfwidth": 25e-6})
    return cfg, build_model(cfg)


def _run(cfg, model, backend, tip_load="spring", k=1e10, iterations=40):
    sysm = build_tip_system(model, backend, tip_load, k)
    dv, contact = tip_indentation(cfg, model)
    return run_stepping(sysm, dv, contact, friction_rule(cfg), cfg.quasistatic.step, iterations)


@pytest.mark.parametrize("tip_load", ["spring", "constraint"])
def test_condensed_equals_full(small, tip_load):
    cfg, model = small
    a = _run(cfg, model, "condensed", tip_load)
    b = _run(cfg, model, "full", tip_load)
    assert np.array_equal(a.slipped, b.slipped)
    scale = np.abs(a.fy).max()
    assert np.abs(a.fx - b.fx).max() / scale < 1e-8
    assert np.abs(a.fy - b.fy).max() / scale < 1e-8
    assert np.abs(a.u - b.u).max() / np.abs(a.v).max() < 1e-8
    assert a.slipped.any(), "the comparison must include slipped (released) tips"


def test_condensed_equals_full_with_rigid_patches_and_coulomb(small_patch):
    cfg, model = small_patch
    assert max(np.asarray(p).shape[0] for p in model.tip_patches) > 1
    cfg = cfg.replace(**{"friction.law": "coulomb", "friction.mu_kinetic": 0.1})
    a = _run(cfg, model, "condensed", iterations=25)
    b = _run(cfg, model, "full", iterations=25)
    scale = np.abs(a.fy).max()
    assert np.array_equal(a.slipped, b.slipped) and a.slipped.any()
    assert np.abs(a.fx - b.fx).max() / scale < 1e-8
    assert np.abs(a.fy - b.fy).max() / scale < 1e-8


def test_spring_converges_to_constraint_with_its_compliance(small):
    cfg, model = small
    S = build_tip_system(model).S
    c = _run(cfg, model, "condensed", "constraint", iterations=2)
    diffs = []
    for k in (1e8, 1e10):
        s = _run(cfg, model, "condensed", "spring", k, iterations=2)
        diffs.append(np.abs(s.fy[0] - c.fy[0]).max() / np.abs(c.fy[0]).max())
    # first-order in the compliance: error ~ |S|/k, and 100x smaller for a 100x stiffer spring
    assert diffs[0] < 10 * np.abs(S).max() / 1e8
    assert 50 < diffs[0] / diffs[1] < 200


def test_manufactured_two_dof_system():
    a, b, c = 3.0e4, -1.0e4, 5.0e4
    S = np.array([[a, b], [b, c]])
    k = 1e10
    # both DOFs on springs: (S + k I) u = k t
    t = np.array([[1e-6, -2e-6]])
    sysm = TipSystem(S, "condensed", "spring", k)
    u, f = sysm.solve(t, np.array([[HELD, HELD]]))
    u_ex = np.linalg.solve(S + k * np.eye(2), k * t.ravel())
    assert np.allclose(u.ravel(), u_ex, rtol=1e-12, atol=0)
    assert np.allclose(f.ravel(), k * (t.ravel() - u_ex), rtol=1e-6)
    # relation f_x = r f_y with y constrained: (a ux + b uy) = r (b ux + c uy)
    r = -0.15
    u, f = TipSystem(S, "condensed", "constraint", k).solve(t, np.array([[RELATION, HELD]]), np.array([r]))
    assert np.isclose(f[0, 0], r * f[0, 1], rtol=1e-12)
    ux = (r * c - b) * t[0, 1] / (a - r * b)
    assert np.isclose(u[0, 0], ux, rtol=1e-12)
    # free y and released x: no force at all -> zero displacement
    u, f = TipSystem(S, "condensed", "constraint", k).solve(t, np.array([[RELATION, FREE]]))
    assert np.allclose(u, 0) and np.allclose(f, 0)


def test_condensed_stiffness_is_symmetric_positive_definite_and_mirror_symmetric(small):
    _, model = small
    S = build_tip_system(model).S
    n = S.shape[0] // 2
    assert np.allclose(S, S.T, rtol=0, atol=1e-12 * np.abs(S).max())
    assert np.linalg.eigvalsh(S).min() > 0
    # mirror x -> W - x: tip k <-> n-1-k, x components change sign
    P = np.zeros_like(S)
    for k in range(n):
        m = n - 1 - k
        P[2 * m, 2 * k] = -1.0
        P[2 * m + 1, 2 * k + 1] = 1.0
    assert np.abs(P @ S @ P.T - S).max() < 1e-9 * np.abs(S).max()


def test_patch_transformation_is_a_rigid_translation_tie(small_patch):
    _, model = small_patch
    ndof = model.fe.ndof
    T, index = patch_transformation(ndof, model.tips, model.tip_patches)
    rng = np.random.default_rng(0)
    u = T @ rng.standard_normal(T.shape[1])
    for (tx, ty), patch in zip(model.tips, model.tip_patches):
        patch = np.asarray(patch)
        assert np.all(u[patch[:, 0]] == u[tx]) and np.all(u[patch[:, 1]] == u[ty])
    # T^T sums patch forces onto the apex: a unit force on every patch node gives the patch size
    f = np.zeros(ndof)
    p0 = np.asarray(model.tip_patches[0])
    f[p0[:, 1]] = 1.0
    assert (T.T @ f)[index[model.tips[0, 1]]] == p0.shape[0]
