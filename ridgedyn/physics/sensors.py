"""Virtual sensors: stress at probe points inside the skin and the base sensor (traction averaged over a patch of the base).

Both are linear maps of the FE state, precomputed once as small gather/weight
tables so that the time loop evaluates them at every sample for the cost of a
few hundred multiplications.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import ElementTriP2, ElementVector, FacetBasis, LinearForm, asm
from skfem.assembly import CellBasis

from ridgedyn.fem.assembly import plane_lame
from ridgedyn.fem.model import boundary_dof_pairs


@dataclass(frozen=True)
class StressProbes:
    """Stress ``(sxx, syy, sxy)`` (Pa) at points: ``sigma[p, c] = sum_j W[p, c, j] u[dofs[p, j]]``.

    Attributes
    ----------
    points : (2, n_probe) probe coordinates (m).
    dofs : int (n_probe, nd)
        DOFs of the element containing each probe.
    W : (n_probe, 3, nd)
        Weights (Pa/m).
    """

    points: np.ndarray
    dofs: np.ndarray
    W: np.ndarray

    def evaluate(self, u: np.ndarray) -> np.ndarray:
        """Stresses (n_probe, 3) of the displacement ``u`` (ndof,) (NumPy or JAX arrays)."""
        return (self.W * u[self.dofs][:, None, :]).sum(-1)


def apex_probes(model, depth: float) -> StressProbes:
    """One stress probe under each ridge apex, ``depth`` (m) below the ridge roots.

    ``depth`` in ``[0, skin_thickness)`` (checked by :func:`ridgedyn.physics.preflight.check_dynamic`);
    at 0 the probe sits just inside the slab, so that it falls in an element of the slab.
    """
    h = model.geometry.skin_thickness
    y = min(h - depth, h * (1 - 1e-9))
    return stress_probes(model.fe, np.vstack([model.tip_x, np.full(model.n_ridges, y)]))


def stress_probes(fe, points: np.ndarray) -> StressProbes:
    """Build :class:`StressProbes` for ``points`` (2, n) in the mesh of ``fe`` (an ``FEModel``).

    Strains from the P2 shape-function gradients at the exact point; stress from
    the (plane strain or plane stress) isotropic law of ``fe``.
    """
    points = np.atleast_2d(np.asarray(points, float))
    mesh = fe.mesh
    tind = mesh.element_finder()(points[0], points[1])
    lam, mu = plane_lame(fe.E, fe.nu, fe.plane)
    elem = ElementVector(ElementTriP2())
    dofs, W = [], []
    for p, t in enumerate(tind):
        # local (reference) coordinates of the point in element t
        A = mesh.p[:, mesh.t[:, t]]
        J = np.column_stack([A[:, 1] - A[:, 0], A[:, 2] - A[:, 0]])
        X = np.linalg.solve(J, points[:, p] - A[:, 0])
        cb = CellBasis(mesh, elem, elements=np.array([t]), quadrature=(X[:, None], np.array([1.0])))
        nd = cb.Nbfun
        w = np.zeros((3, nd))
        for i in range(nd):
            g = cb.basis[i][0].grad[:, :, 0, 0]   # g[c, d] = d u_c / d x_d
            exx, eyy, gxy = g[0, 0], g[1, 1], g[0, 1] + g[1, 0]
            w[0, i] = (lam + 2 * mu) * exx + lam * eyy
            w[1, i] = lam * exx + (lam + 2 * mu) * eyy
            w[2, i] = mu * gxy
        dofs.append(cb.element_dofs[:, 0])
        W.append(w)
    return StressProbes(points, np.array(dofs, dtype=np.int64), np.array(W))


@dataclass(frozen=True)
class BaseSensor:
    """The base sensor: normal traction averaged over ``|x - centre| <= width / 2`` of the fixed base.

    ``traction = sum(R[dofs]) / area`` with ``R`` the base reactions (N) and
    ``area`` the consistent tributary area (m^2) of those DOFs (``integral of
    their shape functions`` x depth), exact for a uniform traction.
    """

    dofs: np.ndarray
    area: float
    centre: float
    width: float


def base_sensor(model, centre: float, width: float) -> BaseSensor:
    """The :class:`BaseSensor` centred at ``centre`` (m) of ``width`` (m): base y-DOFs in it and their tributary area (m^2)."""
    fe = model.fe
    fb = FacetBasis(fe.mesh, ElementVector(ElementTriP2()), facets=fe.mesh.boundaries["base"])
    trib = asm(LinearForm(lambda v, w: v[1]), fb) * fe.depth
    base_y = base_y_dofs(model)
    x = fe.basis.doflocs[0, base_y]
    sel = base_y[np.abs(x - centre) <= width / 2 * (1 + 1e-9)]
    if sel.size == 0:
        sel = base_y[[int(np.argmin(np.abs(x - centre)))]]
    return BaseSensor(sel, float(trib[sel].sum()), centre, width)


def base_y_dofs(model) -> np.ndarray:
    """Vertical DOFs of the base nodes (vertices and edge mid-nodes), sorted by x; int array (n_base_nodes,)."""
    return boundary_dof_pairs(model.fe, "base")[:, 1]
