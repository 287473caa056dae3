"""ParaView export of a run's saved fields: displacement, velocity and stress as an XDMF time series.

A run that saved full fields (``output.field_rate > 0``) carries

- ``field_u`` (dims ``field_time``, ``dof``): displacement (m) of every DOF,
- ``field_v`` (same dims, optional): velocity (m/s),
- coordinate ``field_time`` (s),
- attribute ``config``: the resolved configuration (JSON provenance).

The model is rebuilt from that configuration (same mesh, same DOF numbering),
the stress is computed from the P2 displacement with scikit-fem and
L2-projected onto continuous P2 nodal values (one mass factorisation, all
frames at once: the map from displacement to projected stress is linear),
and :class:`meshio.xdmf.TimeSeriesWriter` writes ``fields.xdmf`` +
``fields.h5`` on the 6-node triangles.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

#: Stress point fields written (Pa): Cauchy components and the von Mises equivalent.
STRESS_FIELDS = ("stress_xx", "stress_yy", "stress_xy", "stress_zz", "von_mises")


def load_run(path: str | Path):
    """Read a run file and its configuration.

    Returns
    -------
    ds : xarray.Dataset
    cfg : Config

    Raises
    ------
    UsageError
        When the file is missing, not netCDF, has no ``config`` attribute or no ``field_u``.
    """
    from ridgedyn.errors import UsageError
    from ridgedyn.config import from_dict
    from ridgedyn.results.io import read_netcdf

    p = Path(path)
    if not p.is_file():
        raise UsageError(f"RUN.nc {str(p)!r} does not exist or is not a file")
    try:
        ds = read_netcdf(p)
    except Exception as exc:  # h5py/xarray raise many types for a non-netCDF file
        raise UsageError(f"RUN.nc {str(p)!r} is not a readable netCDF file: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    if "config" not in ds.attrs:
        raise UsageError(f"RUN.nc {str(p)!r} has no 'config' attribute (not a ridgedyn output)")
    try:
        cfg = from_dict(json.loads(ds.attrs["config"]))
    except ValueError as exc:
        raise UsageError(f"RUN.nc {str(p)!r}: its 'config' attribute is not a valid configuration: {exc}") from None
    if "field_u" not in ds:
        raise UsageError(f"RUN.nc {str(p)!r} has no field_u: re-run with output.field_rate > 0 to save fields")
    return ds, cfg


def scalar_basis(model):
    """Scalar P2 basis on the model's mesh and quadrature (for projected nodal stress)."""
    from skfem import ElementTriP2

    return model.fe.basis.with_element(ElementTriP2())


def stress_operators(model, E: float, nu: float, plane: str = "strain"):
    """Linear maps from the displacement DOF vector to L2-projected nodal stress.

    Parameters
    ----------
    model : SkinModel
    E, nu : float
        Young's modulus (Pa) and Poisson's ratio.
    plane : {"strain", "stress"}

    Returns
    -------
    project : callable
        ``project(U)`` with ``U`` (n, ndof) displacements (m) returns a dict
        of :data:`STRESS_FIELDS` -> (n, n_scalar) nodal stresses (Pa) on the
        scalar P2 basis (von Mises from the projected components).
    sbasis : skfem.Basis
        The scalar P2 basis.
    """
    from scipy.sparse.linalg import splu
    from skfem import BilinearForm, asm
    from skfem.helpers import sym_grad, trace
    from skfem.models import mass

    from ridgedyn.fem.assembly import plane_lame

    lam, mu = plane_lame(E, nu, plane)
    lam3, mu3 = plane_lame(E, nu, "strain")  # 3D values, for sigma_zz in plane strain
    vb = model.fe.basis
    sb = scalar_basis(model)

    def comp(i, j):
        @BilinearForm
        def form(u, v, w):
            eps = sym_grad(u)
            s = 2 * mu * eps[i, j]
            if i == j:
                s = s + lam * trace(eps)
            return s * v
        return asm(form, vb, sb)

    @BilinearForm
    def zz(u, v, w):
        return lam3 * trace(sym_grad(u)) * v

    B = {"stress_xx": comp(0, 0), "stress_yy": comp(1, 1), "stress_xy": comp(0, 1)}
    if plane == "strain":
        B["stress_zz"] = asm(zz, vb, sb)
    lu = splu(asm(mass, sb).tocsc())

    def project(U):
        U = np.atleast_2d(np.asarray(U, dtype=float))
        out = {}
        for name, Bc in B.items():
            out[name] = lu.solve(np.ascontiguousarray((Bc @ U.T))).T
        if "stress_zz" not in out:
            out["stress_zz"] = np.zeros_like(out["stress_xx"])
        sxx, syy, szz, sxy = out["stress_xx"], out["stress_yy"], out["stress_zz"], out["stress_xy"]
        out["von_mises"] = np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) + 3 * sxy ** 2)
        return out

    return project, sb


def node_maps(model, sbasis):
    """Index maps onto the export points (the P2 nodes of :func:`ridgedyn.results.vtk.p2_cells`).

    Returns
    -------
    points : (n, 2) float, cells : (nel, 6) int
    xdof : (n,) int
        x-DOF of each point (its y-DOF is ``xdof + 1``).
    sdof : (n,) int
        Scalar-basis DOF of each point.
    """
    from ridgedyn.results.vtk import p2_cells

    pts, cells, xdof = p2_cells(model)
    vb = model.fe.basis
    s_of_x = np.full(vb.N, -1, dtype=np.int64)
    s_of_x[vb.element_dofs[0::2].ravel()] = sbasis.element_dofs.ravel()
    return pts, cells, xdof, s_of_x[xdof]


def export_run(ds, cfg, out_dir: str | Path, model=None, name: str = "fields") -> list[Path]:
    """Write ``out_dir/<name>.xdmf`` (+ ``.h5``): displacement, velocity and stress at every saved time.

    Parameters
    ----------
    ds : xarray.Dataset
        With ``field_u`` (``field_time``, ``dof``) in m, optional ``field_v`` in m/s.
    cfg : Config
        The run's configuration (mesh and material are rebuilt from it).
    out_dir : path
        Existing, writable folder.
    model : SkinModel, optional
        Pass one already built from ``cfg`` to save the rebuild.

    Returns
    -------
    list of Path
        The ``.h5`` and ``.xdmf`` files. Both are written in a temporary folder
        and renamed into place (data first, then the XDMF that points to it).
    """
    import meshio

    from ridgedyn.errors import UsageError
    from ridgedyn.errors import OutputError
    from ridgedyn.fem.model import build_model

    model = model or build_model(cfg)
    U = np.asarray(ds["field_u"].transpose("field_time", "dof").values, dtype=float)
    if U.shape[1] != model.fe.ndof:
        raise UsageError(f"field_u has {U.shape[1]} DOFs but the run's configuration gives a mesh with "
                         f"{model.fe.ndof}: the file does not match its own config")
    V = (np.asarray(ds["field_v"].transpose("field_time", "dof").values, dtype=float)
         if "field_v" in ds else None)
    times = (np.asarray(ds["field_time"].values, dtype=float) if "field_time" in ds.coords
             else np.arange(U.shape[0], dtype=float))
    mat = cfg.material
    project, sb = stress_operators(model, mat.youngs_modulus, mat.poissons_ratio, mat.plane)
    stress = project(U) if U.shape[0] else {k: np.zeros((0, sb.N)) for k in STRESS_FIELDS}
    pts, cells, xdof, sdof = node_maps(model, sb)
    points3 = np.column_stack([pts, np.zeros(len(pts))])
    zeros = np.zeros(len(pts))

    out = Path(out_dir)
    try:
        tmp = Path(tempfile.mkdtemp(dir=out, prefix=f".{name}-"))
    except OSError as exc:
        raise OutputError(f"could not write in {str(out)!r}: {exc.strerror or exc}") from None
    try:
        with contextlib.chdir(tmp):  # meshio writes the .h5 into the current directory
            with meshio.xdmf.TimeSeriesWriter(f"{name}.xdmf") as w:
                w.write_points_cells(points3, [("triangle6", cells)])
                for k, t in enumerate(times):
                    pd = {"displacement": np.column_stack([U[k, xdof], U[k, xdof + 1], zeros])}
                    if V is not None:
                        pd["velocity"] = np.column_stack([V[k, xdof], V[k, xdof + 1], zeros])
                    for f in STRESS_FIELDS:
                        pd[f] = stress[f][k, sdof]
                    w.write_data(float(t), point_data=pd)
        final = []
        for suffix in (".h5", ".xdmf"):
            os.replace(tmp / f"{name}{suffix}", out / f"{name}{suffix}")
            final.append(out / f"{name}{suffix}")
    except OSError as exc:
        raise OutputError(f"could not write {str(out / name)!r}.xdmf/.h5: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final
