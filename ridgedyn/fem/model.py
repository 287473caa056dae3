"""The ridged-skin model: mesh + assembled FE matrices + the named DOF sets every solver needs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridgedyn.config import Config
from ridgedyn.fem.assembly import FEModel, assemble_elasticity
from ridgedyn.fem.geometry import RidgeGeometry
from ridgedyn.fem.mesh import SkinMesh, build_mesh


@dataclass(frozen=True, eq=False)
class SkinModel:
    """Everything a solver needs about the skin.

    Attributes
    ----------
    skin : SkinMesh
    fe : FEModel
    base : int array
        DOFs on the fixed base (both components).
    free : int array
        All other DOFs.
    tips : int array, shape (n_ridges, 2)
        (x, y) DOFs of each apex, left to right.
    top : int array, shape (n_top, 2)
        (x, y) DOFs of every node of the upper surface (vertices and P2 edge
        mid-nodes), sorted by x.
    tip_patches : list of int arrays, each (n_k, 2)
        (x, y) DOFs of the top nodes within ``contact.patch_halfwidth`` of each
        apex (just the apex when the half-width is 0).
    """

    skin: SkinMesh
    fe: FEModel
    base: np.ndarray
    free: np.ndarray
    tips: np.ndarray
    top: np.ndarray
    tip_patches: list

    @property
    def geometry(self) -> RidgeGeometry:
        return self.skin.geometry

    @property
    def n_ridges(self) -> int:
        return self.tips.shape[0]

    @property
    def tip_x(self) -> np.ndarray:
        """Apex x-coordinates (m), shape (n_ridges,)."""
        return self.fe.basis.doflocs[0, self.tips[:, 0]]

    @property
    def top_x(self) -> np.ndarray:
        """x-coordinates (m) of the top nodes, shape (n_top,)."""
        return self.fe.basis.doflocs[0, self.top[:, 0]]


def boundary_dof_pairs(fe: FEModel, boundary: str) -> np.ndarray:
    """The (x, y) DOF pairs of every node (vertices and P2 edge mid-nodes) on a named boundary, sorted by x.

    The pairing is scikit-fem's own: ``basis.get_dofs(boundary)`` lists the vertex DOFs
    (``.nodal['u^1']``, ``.nodal['u^2']``) and the edge mid-node DOFs (``.facet['u^1']``,
    ``.facet['u^2']``) component by component in the same node order, so no coordinates are compared.

    Parameters
    ----------
    fe : FEModel
    boundary : str
        Name of a boundary of ``fe.mesh`` (e.g. ``"top"``, ``"base"``).

    Returns
    -------
    int array, shape (n_nodes, 2)
        ``[:, 0]`` the x-DOF, ``[:, 1]`` the y-DOF of each node, ordered by x (then y) position.
    """
    view = fe.basis.get_dofs(boundary)
    pairs = np.vstack([np.column_stack([view.nodal["u^1"], view.nodal["u^2"]]),
                       np.column_stack([view.facet["u^1"], view.facet["u^2"]])]).astype(np.int64)
    loc = fe.basis.doflocs[:, pairs[:, 0]]
    return pairs[np.lexsort((loc[1], loc[0]))]


def build_model(config: Config | None = None) -> SkinModel:
    """Mesh the skin described by ``config`` and assemble it.

    Parameters
    ----------
    config : Config, optional
        Uses ``geometry``, ``mesh``, ``material`` and ``contact.patch_halfwidth``.
    """
    config = config or Config()
    skin = build_mesh(RidgeGeometry.from_config(config.geometry), config.mesh)
    mat = config.material
    fe = assemble_elasticity(skin.mesh, E=mat.youngs_modulus, nu=mat.poissons_ratio, rho=mat.density,
                             depth=mat.depth, plane=mat.plane)
    base = fe.dofs_on("base")
    free = np.setdiff1d(np.arange(fe.ndof), base)
    tips = fe.basis.nodal_dofs[:, skin.apex_nodes].T.astype(np.int64)
    top = boundary_dof_pairs(fe, "top")
    top_loc = fe.basis.doflocs[:, top[:, 0]]
    hw = config.contact.patch_halfwidth
    patches = []
    apex_y = skin.geometry.apex_y
    for xa, dofs in zip(fe.basis.doflocs[0, tips[:, 0]], tips):
        if hw > 0:
            near = np.abs(top_loc[0] - xa) <= hw * (1 + 1e-9)
            if skin.geometry.profile != "flat":  # stay on this ridge's summit
                near &= top_loc[1] > apex_y - skin.geometry.ridge_height / 2
            patches.append(top[near])
        else:
            patches.append(dofs[None, :])
    return SkinModel(skin, fe, base, free, tips, top, patches)
