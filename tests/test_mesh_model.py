"""The ridged-skin mesh, its named sets, condensation, symmetry and the skin's modal convergence."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from ridgedyn.config import INCH, Config, ConfigError, load_config
from ridgedyn.fem.assembly import condense, natural_frequencies, reaction
from ridgedyn.fem.geometry import RidgeGeometry, fillet_drop
from ridgedyn.fem.model import build_model


@pytest.fixture(scope="module")
def default_model():
    return build_model(Config())


@pytest.mark.parametrize("profile, min_angle", [("triangle", 30.0), ("rounded", 30.0), ("flat", 30.0),
                                                ("trapezoid", 20.0)])  # the summit map stretches the flanks
def test_mesh_quality_sets_and_exact_symmetry(profile, min_angle):
    cfg = load_config(overrides={"geometry.ridge_profile": profile, "geometry.n_ridges": 5})
    m = build_model(cfg)
    sk = m.skin
    g = m.geometry
    assert sk.min_angle > min_angle
    # apexes are mesh vertices at the exact apex coordinates, left to right
    np.testing.assert_allclose(sk.mesh.p[0, sk.apex_nodes], g.apex_x, atol=1e-15)
    np.testing.assert_allclose(sk.mesh.p[1, sk.apex_nodes], g.apex_y, atol=1e-15)
    assert np.all(np.diff(m.tip_x) > 0)
    # base DOFs lie on y = 0, top nodes on the upper profile (vertices and mid-nodes)
    assert np.all(np.abs(m.fe.basis.doflocs[1, m.base]) < 1e-15)
    top = m.top[:, 0]
    if profile == "rounded":  # P2 mid-nodes sit on straight chords of the arc: check the vertices
        top = top[np.isin(top, m.fe.basis.nodal_dofs[0])]
    top_xy = m.fe.basis.doflocs[:, top]
    np.testing.assert_allclose(top_xy[1], g.skin_thickness + g.top_height(top_xy[0]), rtol=0, atol=1e-12)
    # exact mirror symmetry of the node cloud
    p = sk.mesh.p
    mirrored = np.vstack([g.width - p[0], p[1]])
    from scipy.spatial import cKDTree
    d, _ = cKDTree(p.T).query(mirrored.T)
    assert d.max() < 1e-15
    assert sk.mesh.boundaries["base"].size > 0 and sk.mesh.boundaries["top"].size > 0


def test_building_a_mesh_logs_nothing(caplog):
    """The builder hands skfem C-contiguous arrays: skfem otherwise copies them and logs a warning to
    stderr ("Transforming over 1000 elements to C_CONTIGUOUS"), which reached the output of ``--quiet`` runs."""
    import logging
    with caplog.at_level(logging.WARNING, logger="skfem"):
        build_model(load_config(preset="thesis", overrides={"geometry.n_ridges": 60}))   # 1020 coarse triangles
    assert [r.getMessage() for r in caplog.records if r.name.startswith("skfem")] == []


def test_rounded_profile_geometry():
    g = RidgeGeometry(profile="rounded", tip_radius=40e-6)
    xt, _, drop = fillet_drop(g.ridge_period, g.ridge_height, g.tip_radius)
    xc = g.apex_x[0]
    # continuous at the tangent points, apex lowered by the fillet drop
    tri = RidgeGeometry(profile="triangle")
    assert g.top_height(np.array([xc + xt]))[0] == pytest.approx(tri.top_height(np.array([xc + xt]))[0], rel=1e-9)
    assert g.top_height(np.array([xc]))[0] == pytest.approx(g.ridge_height - drop, rel=1e-12)


@pytest.mark.parametrize("top_width", [INCH / 128, 150e-6, 260e-6])
@pytest.mark.parametrize("size", [INCH / 256, INCH / 512])
def test_trapezoid_summit_edges_are_vertices(top_width, size):
    """Every summit is flat over exactly top_width, its two edges are vertices, at any mesh size."""
    cfg = load_config(overrides={"geometry.ridge_profile": "trapezoid", "geometry.top_width": top_width,
                                 "geometry.n_ridges": 3, "mesh.size": size, "mesh.tip_refinement": 0})
    m = build_model(cfg)
    g, p = m.geometry, m.skin.mesh.p
    for xa in g.apex_x:
        on = np.abs(p[1] - g.apex_y) < 1e-15
        xs = p[0, on & (np.abs(p[0] - xa) < g.ridge_period / 2)]
        assert xs.min() == pytest.approx(xa - top_width / 2, abs=1e-15)
        assert xs.max() == pytest.approx(xa + top_width / 2, abs=1e-15)
    assert m.geometry.top_height(g.apex_x + top_width / 2)[0] == pytest.approx(g.ridge_height, rel=1e-12)


@pytest.mark.parametrize("overrides, field", [
    ({"geometry.top_width": INCH / 64}, "geometry.top_width"),            # as wide as the ridge
    ({"geometry.top_width": 20e-6}, "geometry.top_width"),                 # narrower than one element
    ({"mesh.size": INCH / 100}, "mesh.size"),                              # no vertex line inside a half ridge
])
def test_trapezoid_bad_input_names_the_field(overrides, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        build_model(load_config(overrides={"geometry.ridge_profile": "trapezoid", **overrides}))


def _summit_stiffness(profile, level):
    """Normal and tangential stiffness (N/m per ridge) of the bonded summit: plateau nodes (or the apex) moved rigidly."""
    cfg = load_config(overrides={"geometry.ridge_profile": profile, "geometry.n_ridges": 4, "mesh.tip_refinement": 0,
                                 "mesh.size": INCH / 256 / 2 ** level})
    m = build_model(cfg)
    K, g = m.fe.K.tocsr(), m.geometry
    y = m.fe.basis.doflocs[1, m.top[:, 0]]
    summit = m.top[y > g.apex_y - 1e-12]
    fixed = np.concatenate([m.base, summit.ravel()])
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    lu = spla.splu(K[free][:, free].tocsc())
    out = []
    for comp in (1, 0):
        u = np.zeros(K.shape[0])
        u[summit[:, comp]] = 1e-6
        u[free] = lu.solve(-(K[free][:, fixed] @ u[fixed]))
        out.append((K @ u)[summit[:, comp]].sum() / 1e-6 / g.n_ridges)
    return np.array(out)


def test_flat_summit_stiffness_converges_where_a_sharp_apex_does_not():
    """The load path into a flat summit has an integrable edge singularity: its stiffness converges at
    rate ~1 in h. A point load at a sharp apex has a log singularity: the stiffness falls by a near-constant
    amount per halving of h and never converges (this is why sharp-apex dynamics is not mesh-converged)."""
    trap = np.array([_summit_stiffness("trapezoid", k) for k in range(3)])
    tri = np.array([_summit_stiffness("triangle", k) for k in range(3)])
    d = np.abs(np.diff(trap, axis=0))
    rate = np.log2(d[0] / d[1])
    assert np.all(rate > 0.7)
    assert np.all(d[1] / trap[2] < 0.005)
    drop = -np.diff(tri, axis=0) / tri[:-1]
    assert np.all(drop > 0.05)
    assert np.all(drop[1] > 0.8 * drop[0])  # no sign of convergence


def test_uniform_indentation_is_mirror_symmetric(default_model):
    m = default_model
    c = condense(m.fe.K, m.tips.ravel(), m.base)
    u = np.zeros(c.keep.size)
    u[1::2] = -2e-6
    f = (c.S @ u).reshape(-1, 2)
    assert f[0, 1] == pytest.approx(f[-1, 1], rel=1e-10)       # same normal force on tip 1 and tip N
    assert f[0, 0] == pytest.approx(-f[-1, 0], rel=1e-10)      # opposite tangential force
    np.testing.assert_allclose(f[:, 1], f[::-1, 1], rtol=1e-10)


def test_thesis_preset_force_calibration(default_model):
    """Sum of the 20 tip normal forces at 2 um lies in the thesis's 0.26-1.29 N (its Fig. 11)."""
    m = default_model
    c = condense(m.fe.K, m.tips.ravel(), m.base)
    u = np.zeros(c.keep.size)
    u[1::2] = -2e-6
    total = -(c.S @ u)[1::2].sum()
    assert 0.26 < total < 1.29
    assert total == pytest.approx(0.59, abs=0.02)


def test_condensation_equals_full_solve(default_model):
    m = default_model
    c = condense(m.fe.K, m.tips.ravel(), m.base)
    rng = np.random.default_rng(0)
    u_tip = 1e-6 * rng.standard_normal(c.keep.size)
    u = c.recover(u_tip)
    # the recovered field is in equilibrium with zero load away from the tips and the base ...
    r = m.fe.K @ u
    others = np.setdiff1d(np.arange(m.fe.ndof), np.union1d(c.keep, m.base))
    assert np.abs(r[others]).max() < 1e-9 * np.abs(r[c.keep]).max()
    # ... and its tip reactions are S @ u_tip
    np.testing.assert_allclose(reaction(m.fe.K, u, c.keep), c.S @ u_tip, rtol=1e-9, atol=1e-12 * np.abs(c.S).max())


def test_skin_lowest_frequency_converges_under_refinement():
    f1 = []
    for size in (0.0254 / 128, 0.0254 / 256, 0.0254 / 512):
        m = build_model(load_config(overrides={"mesh.size": size, "mesh.tip_refinement": 0}))
        f1.append(natural_frequencies(m.fe.K, m.fe.M, m.free, 1)[0])
    d1, d2 = abs(f1[1] - f1[0]), abs(f1[2] - f1[1])
    # monotone convergence from above (a Rayleigh quotient); the rate (~1.3) is set by the stress
    # singularity where the fixed base meets the free sides, not by the P2 order
    assert f1[0] > f1[1] > f1[2]
    assert d2 < d1 / 2
    assert d2 / f1[2] < 5e-4


def test_bring_your_own_mesh():
    """assemble_elasticity takes any scikit-fem MeshTri."""
    from skfem import MeshTri
    from ridgedyn.fem.assembly import assemble_elasticity
    m = MeshTri.init_circle(2)
    model = assemble_elasticity(m, E=1e5, nu=0.45, rho=1000.0, depth=0.01, plane="stress")
    assert model.K.shape == (model.ndof, model.ndof)
    assert spla.norm(model.K - model.K.T) < 1e-10 * spla.norm(model.K)
    # rigid-body motions are in the null space
    x, y = model.basis.doflocs
    comp = np.zeros(model.ndof, int)
    comp[model.basis.nodal_dofs[1]] = 1
    comp[model.basis.facet_dofs[1]] = 1
    rot = np.where(comp == 0, -y, x)
    assert np.abs(model.K @ rot).max() < 1e-8 * np.abs(model.K).max()
