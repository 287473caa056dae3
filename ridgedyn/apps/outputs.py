"""Run outputs written by the commands and the main job: the dynamic run's files and the mesh's files."""
from __future__ import annotations

from ridgedyn.files import write_json


def write_dynamic_outputs(out, ds, cfg, wall):
    """Write `dynamic.nc`, `summary.json` (with wall time and step rate) and the figures of a run; return the summary."""
    from ridgedyn.solvers.run import summarize
    from ridgedyn.results.io import save_figure, write_netcdf

    write_netcdf(ds, out / "dynamic.nc", cfg)
    s = summarize(ds)
    s.update(wall_time_s=wall, steps_per_second=s["steps"] / wall if wall > 0 else None,
             ndof=int(ds.attrs["ndof"]), sample_rate=float(ds.attrs["sample_rate"]))
    write_json(out / "summary.json", s, cfg)
    if cfg.output.figures and ds.sizes["time"] > 1:
        from ridgedyn.apps.plots.dynamic import plot_contact_raster, plot_energies, plot_forces

        save_figure(plot_forces(ds), out / "forces.png")
        save_figure(plot_contact_raster(ds), out / "contact_states.png")
        save_figure(plot_energies(ds), out / "energies.png")
    return s


def write_mesh_outputs(model, cfg, out, extra: dict | None = None, name: str = "mesh.json") -> dict:
    """Write ``mesh.vtu``, ``mesh.png`` (if figures are on) and a JSON of the mesh quality (+ ``extra``)."""
    from ridgedyn.results.io import save_figure
    from ridgedyn.apps.plots.mesh import plot_mesh
    from ridgedyn.results.vtk import write_mesh

    q = model.skin.quality()
    q.update(dofs=int(model.fe.ndof), free_dofs=int(model.free.size), tips=int(model.n_ridges), **(extra or {}))
    write_mesh(out / "mesh.vtu", model)
    if cfg.output.figures:
        save_figure(plot_mesh(model), out / "mesh.png")
    write_json(out / name, q, cfg)
    return q

