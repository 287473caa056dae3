"""Verification of the P2 elasticity core: patch test, manufactured solution rates, Cook's membrane,
lumped mass, analytic natural frequencies."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import Basis, Functional, LinearForm, MeshTri, asm, condense as skcondense, solve
from skfem.helpers import dot, ddot, sym_grad

from ridgedyn.fem.assembly import assemble_elasticity, natural_frequencies, plane_lame

E, NU = 1.0, 0.3


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_patch_test_linear_field_is_exact(plane):
    """Any linear displacement imposed on the boundary is reproduced exactly inside (no body force)."""
    m = MeshTri.init_sqsymmetric().refined(2)
    rng = np.random.default_rng(1)
    p = m.p.copy()
    interior = m.interior_nodes()
    p[:, interior] += 0.02 * rng.standard_normal((2, interior.size))  # distort: patch test on irregular mesh
    m = MeshTri(p, m.t)
    model = assemble_elasticity(m, E=E, nu=NU, rho=1.0, plane=plane)
    A = np.array([[1e-3, 2e-3], [-3e-3, 0.5e-3]])
    c = np.array([1e-4, -2e-4])
    x = model.basis.doflocs
    comp = np.zeros(model.ndof, dtype=int)
    comp[model.basis.nodal_dofs[1]] = 1
    comp[model.basis.facet_dofs[1]] = 1
    exact = (A @ x)[comp, np.arange(model.ndof)] + c[comp]
    D = model.basis.get_dofs().all()
    u = solve(*skcondense(model.K, np.zeros(model.ndof), x=exact, D=D))
    assert np.max(np.abs(u - exact)) < 1e-12


def _manufactured(n_refine):
    """Plane strain on the unit square, u = (sin(pi x) sin(pi y), x (1 - x) y (1 - y)) / 10, clamped boundary."""
    lam, mu = plane_lame(E, NU, "strain")
    m = MeshTri.init_sqsymmetric().refined(n_refine)
    model = assemble_elasticity(m, E=E, nu=NU, rho=1.0)
    basis = model.basis

    def u_exact(x, y):
        return np.array([np.sin(np.pi * x) * np.sin(np.pi * y), x * (1 - x) * y * (1 - y)]) / 10

    def body_force(x, y):
        # f = -div sigma for the exact field (derived by hand, checked numerically below)
        s, c, pi = np.sin, np.cos, np.pi
        ux_xx = -pi ** 2 * s(pi * x) * s(pi * y)
        ux_yy = -pi ** 2 * s(pi * x) * s(pi * y)
        ux_xy = pi ** 2 * c(pi * x) * c(pi * y)
        uy_xx = -2 * y * (1 - y)
        uy_yy = -2 * x * (1 - x)
        uy_xy = (1 - 2 * x) * (1 - 2 * y)
        fx = (lam + 2 * mu) * ux_xx + mu * ux_yy + (lam + mu) * uy_xy
        fy = (lam + 2 * mu) * uy_yy + mu * uy_xx + (lam + mu) * ux_xy
        return -np.array([fx, fy]) / 10

    @LinearForm
    def load(v, w):
        return dot(body_force(*w.x), v)

    f = asm(load, basis)
    D = basis.get_dofs().all()
    u = solve(*skcondense(model.K, f, D=D))
    uh = basis.interpolate(u)

    @Functional
    def l2(w):
        return dot(w["uh"] - u_exact(*w.x), w["uh"] - u_exact(*w.x))

    def grad_exact(x, y):
        pi, s, c = np.pi, np.sin, np.cos
        return np.array([[pi * c(pi * x) * s(pi * y), pi * s(pi * x) * c(pi * y)],
                         [(1 - 2 * x) * y * (1 - y), x * (1 - x) * (1 - 2 * y)]]) / 10

    @Functional
    def energy(w):
        e = sym_grad(w["uh"]) - 0.5 * (grad_exact(*w.x) + np.swapaxes(grad_exact(*w.x), 0, 1))
        tr = e[0, 0] + e[1, 1]
        return 2 * mu * ddot(e, e) + lam * tr ** 2

    h = 1.0 / 2 ** n_refine
    return h, np.sqrt(l2.assemble(basis, uh=uh)), np.sqrt(energy.assemble(basis, uh=uh))


def test_manufactured_solution_convergence_rates():
    """Fitted rates: L2 ~ h^3 and energy norm ~ h^2 for P2."""
    data = np.array([_manufactured(n) for n in (1, 2, 3, 4)])
    h, el2, een = data.T
    rate_l2 = np.polyfit(np.log(h), np.log(el2), 1)[0]
    rate_en = np.polyfit(np.log(h), np.log(een), 1)[0]
    assert rate_l2 == pytest.approx(3.0, abs=0.2)
    assert rate_en == pytest.approx(2.0, abs=0.15)


def test_cooks_membrane_benchmark():
    """Cook's membrane (E=1, nu=1/3, plane stress, unit total shear on the right edge):
    vertical displacement at the middle of the loaded edge (48, 52); converged reference 23.96-23.97
    (Cook 1989; also the value used by FinEtools' Cook plane-stress tutorial, quadratic triangles)."""
    m = MeshTri.init_tensor(np.linspace(0, 1, 17), np.linspace(0, 1, 17))
    X, Y = m.p
    x = 48 * X
    y = 44 * X + Y * (44 + 16 * X - 44 * X)  # left edge 0..44, right edge 44..60
    m = MeshTri(np.vstack([x, y]), m.t).with_boundaries({"left": lambda p: p[0] < 1e-9,
                                                          "right": lambda p: p[0] > 48 - 1e-9})
    model = assemble_elasticity(m, E=1.0, nu=1 / 3, rho=1.0, plane="stress")
    fb = Basis(m, model.basis.elem, quadrature=model.basis.quadrature).boundary("right")

    @LinearForm
    def traction(v, w):
        return v[1] * (1.0 / 16.0)  # total force 1 over edge length 16

    f = asm(traction, fb)
    D = model.basis.get_dofs("left").all()
    u = solve(*skcondense(model.K, f, D=D))
    corner = np.nonzero((np.abs(model.basis.doflocs[0] - 48) < 1e-9) & (np.abs(model.basis.doflocs[1] - 52) < 1e-9))[0]
    v_corner = u[corner[1]]
    assert v_corner == pytest.approx(23.96, rel=0.005)


def test_hrz_lumped_mass_positive_and_total():
    m = MeshTri.init_sqsymmetric().refined(2).scaled((2.0, 0.5))
    rho, depth = 1100.0, 0.01
    model = assemble_elasticity(m, E=1e5, nu=0.4, rho=rho, depth=depth)
    ml = model.M_lumped
    assert np.all(ml > 0)
    area = 2.0 * 0.5
    assert ml[0::2].sum() == pytest.approx(rho * area * depth, rel=1e-12)
    assert ml[1::2].sum() == pytest.approx(rho * area * depth, rel=1e-12)
    # row-sum lumping would give P2 vertices non-positive mass: the reason HRZ is used
    rowsum = np.asarray(model.M.sum(axis=1)).ravel()
    assert rowsum[model.basis.nodal_dofs.ravel()].max() <= 1e-12 * rowsum.max()


def test_depth_scales_forces_linearly():
    m = MeshTri.init_symmetric().refined(1)
    a = assemble_elasticity(m, E=2.0, nu=0.25, rho=1.0, depth=1.0)
    b = assemble_elasticity(m, E=2.0, nu=0.25, rho=1.0, depth=0.3)
    assert spla.norm(b.K - 0.3 * a.K) < 1e-12 * spla.norm(a.K)


def test_natural_frequencies_of_sliding_square_match_analytic():
    """Square with u.n = 0 on every side (tangential slip free): exact modes are P-waves
    omega = c_p pi |k| (m,n >= 0) and S-waves omega = c_s pi |k| (m,n >= 1), k = (m/a, n/b)."""
    a = 1.0
    rho, nu, E_ = 2.0, 0.3, 3.0
    m = MeshTri.init_sqsymmetric().refined(4).with_boundaries({
        "lr": lambda p: (p[0] < 1e-9) | (p[0] > a - 1e-9), "bt": lambda p: (p[1] < 1e-9) | (p[1] > a - 1e-9)})
    model = assemble_elasticity(m, E=E_, nu=nu, rho=rho)
    fixed = np.union1d(model.basis.get_dofs("lr").all("u^1"), model.basis.get_dofs("bt").all("u^2"))
    free = np.setdiff1d(np.arange(model.ndof), fixed)
    f = natural_frequencies(model.K, model.M, free, n=5)
    lam, mu = plane_lame(E_, nu)
    cp, cs = np.sqrt((lam + 2 * mu) / rho), np.sqrt(mu / rho)
    exact = sorted([cp * np.pi * np.hypot(i, j) / a for i in range(4) for j in range(4) if i + j > 0] +
                   [cs * np.pi * np.hypot(i, j) / a for i in range(1, 4) for j in range(1, 4)])
    exact = np.array(exact[:5]) / (2 * np.pi)
    np.testing.assert_allclose(f, exact, rtol=2e-3)
    # the lumped mass (used by the explicit solver) converges to the same values
    fl = natural_frequencies(model.K, model.M_lumped, free, n=5)
    np.testing.assert_allclose(fl, exact, rtol=1e-2)


def test_hrz_single_p2_triangle_known_ratios():
    """HRZ on one 6-node triangle: vertices 3/57 and mid-sides 16/57 of the element mass (Hinton et al. 1976)."""
    m = MeshTri(np.array([[0.0, 2.0, 0.3], [0.0, 0.1, 1.5]]), np.array([[0], [1], [2]]))
    model = assemble_elasticity(m, E=1.0, nu=0.3, rho=7.0, depth=0.5)
    mass = 7.0 * 0.5 * 0.5 * abs(2.0 * 1.5 - 0.1 * 0.3)
    np.testing.assert_allclose(model.M_lumped[model.basis.nodal_dofs[0]], 3 / 57 * mass, rtol=1e-12)
    np.testing.assert_allclose(model.M_lumped[model.basis.facet_dofs[0]], 16 / 57 * mass, rtol=1e-12)
