"""ParaView output of the mesh and of displacement fields (meshio)."""
from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from ridgedyn.files import atomic_write


def p2_cells(model) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 2) and 6-node triangle connectivity (nel, 6) of the P2 DOF nodes.

    Node ``i`` of the returned points carries DOFs ``basis.nodal/facet`` in the
    order of ``model.fe.basis.element_dofs[::2]``.
    """
    b = model.fe.basis
    xdofs = b.element_dofs[0::2]           # (6, nel): x-DOF of each local node
    uniq, inv = np.unique(xdofs, return_inverse=True)
    pts = b.doflocs[:, uniq].T
    return pts, inv.reshape(xdofs.shape).T, uniq


def write_mesh(path: str | Path, model, point_data: dict | None = None) -> Path:
    """Write the skin mesh as a VTU (quadratic triangles) with optional point fields.

    Parameters
    ----------
    point_data : dict name -> ndarray (ndof,)
        Nodal vector fields on the full DOF vector (m, m/s, ...); written as 3-vectors.
    """
    pts, cells, xd = p2_cells(model)
    pd = {}
    for name, u in (point_data or {}).items():
        u = np.asarray(u)
        pd[name] = np.column_stack([u[xd], u[xd + 1], np.zeros(xd.size)])
    mesh = meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]), [("triangle6", cells)], point_data=pd)
    return atomic_write(path, lambda p: meshio.write(p, mesh, file_format="vtu"))
