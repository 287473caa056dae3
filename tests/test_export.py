"""ParaView export and animation, on a synthetic run built from a static solve (no dynamic solver needed)."""
import contextlib
import io

import meshio
import numpy as np
import pytest
import xarray as xr
from skfem import condense, solve

from ridgedyn.cli import main
from ridgedyn.config import Config
from ridgedyn.results.export import STRESS_FIELDS, export_run, node_maps, stress_operators
from ridgedyn.fem.assembly import plane_lame
from ridgedyn.results.io import write_netcdf
from ridgedyn.fem.model import build_model

CFG = Config().replace(**{"geometry.n_ridges": 3, "mesh.tip_refinement": 0})
TIMES = np.linspace(0.0, 4e-3, 5)
SCALE = TIMES / TIMES[-1]


@pytest.fixture(scope="module")
def model():
    return build_model(CFG)


@pytest.fixture(scope="module")
def static_u(model):
    """Base clamped, apexes pushed down 2 um and sideways 1 um: an equilibrium field."""
    K = model.fe.K
    x = np.zeros(model.fe.ndof)
    x[model.tips[:, 0]] = 1e-6
    x[model.tips[:, 1]] = -2e-6
    D = np.concatenate([model.base, model.tips.ravel()])
    return solve(*condense(K, np.zeros(model.fe.ndof), x=x, D=D))


def _run_dataset(u):
    ds = xr.Dataset(
        {"field_u": (("field_time", "dof"), SCALE[:, None] * u[None, :]),
         "field_v": (("field_time", "dof"), np.full((TIMES.size, 1), 1 / TIMES[-1]) * u[None, :]),
         "contact_state": (("time", "tip"), np.array([[0, 0, 0], [1, 1, 1], [1, 2, 1], [2, 2, 2], [2, 2, 2]]),
                           {"flag_values": [0, 1, 2], "flag_meanings": "open stick slip"})},
        coords={"field_time": TIMES, "time": TIMES})
    return ds


def _affine(model, A):
    X = model.fe.basis.doflocs
    u = np.empty(model.fe.ndof)
    u[0::2] = (A[0, 0] * X[0] + A[0, 1] * X[1])[0::2]
    u[1::2] = (A[1, 0] * X[0] + A[1, 1] * X[1])[1::2]
    return u


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_stress_of_affine_displacement_is_hookes_law_everywhere(model, plane):
    """A linear displacement has constant strain; its projected stress is exact at every node."""
    A = np.array([[1e-3, 2e-3], [-5e-4, 3e-3]])
    E, nu = 8e4, 0.4
    proj, _ = stress_operators(model, E, nu, plane)
    s = proj(_affine(model, A)[None])
    lam, mu = plane_lame(E, nu, plane)
    eps = 0.5 * (A + A.T)
    tr = np.trace(eps)
    want = {"stress_xx": lam * tr + 2 * mu * eps[0, 0], "stress_yy": lam * tr + 2 * mu * eps[1, 1],
            "stress_xy": 2 * mu * eps[0, 1]}
    lam3 = plane_lame(E, nu, "strain")[0]
    want["stress_zz"] = lam3 * tr if plane == "strain" else 0.0
    sx, sy, sz, sxy = (want[k] for k in ("stress_xx", "stress_yy", "stress_zz", "stress_xy"))
    want["von_mises"] = np.sqrt(0.5 * ((sx - sy) ** 2 + (sy - sz) ** 2 + (sz - sx) ** 2) + 3 * sxy ** 2)
    for k in STRESS_FIELDS:
        np.testing.assert_allclose(s[k], want[k], rtol=1e-9, atol=1e-9 * abs(want["von_mises"]))


def test_rigid_motion_has_no_stress(model):
    X = model.fe.basis.doflocs
    u = np.empty(model.fe.ndof)
    th = 1e-3  # infinitesimal rotation + translation
    u[0::2] = (3e-6 - th * X[1])[0::2]
    u[1::2] = (-1e-6 + th * X[0])[1::2]
    s = stress_operators(model, 8e4, 0.4)[0](u[None])
    assert max(np.abs(v).max() for v in s.values()) < 1e-9 * 8e4 * th


def test_export_cli_writes_time_series_and_gif(tmp_path, model, static_u):
    run = write_netcdf(_run_dataset(static_u), tmp_path / "run.nc", CFG)
    out = tmp_path / "exp"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["export", str(run), "-o", str(out), "--animate", "--fps", "5"])
    assert rc == 0, err.getvalue()
    assert sorted(p.name for p in out.iterdir()) == ["animation.gif", "fields.h5", "fields.xdmf"]

    proj, sb = stress_operators(model, CFG.material.youngs_modulus, CFG.material.poissons_ratio)
    s_static = proj(static_u[None])
    pts, cells, xdof, sdof = node_maps(model, sb)
    with meshio.xdmf.TimeSeriesReader(out / "fields.xdmf") as r:
        points, cells_read = r.read_points_cells()
        assert cells_read[0].type == "triangle6" and cells_read[0].data.shape == cells.shape
        np.testing.assert_allclose(points[:, :2], pts)
        assert r.num_steps == TIMES.size
        for k in range(r.num_steps):
            t, pd, _ = r.read_data(k)
            assert t == pytest.approx(TIMES[k])
            np.testing.assert_array_equal(pd["displacement"][:, 0], SCALE[k] * static_u[xdof])
            np.testing.assert_array_equal(pd["displacement"][:, 1], SCALE[k] * static_u[xdof + 1])
            np.testing.assert_allclose(pd["velocity"][:, 1], static_u[xdof + 1] / TIMES[-1])
            for f in STRESS_FIELDS:  # linear in u: each frame is the static stress scaled
                np.testing.assert_allclose(pd[f], SCALE[k] * s_static[f][0, sdof], rtol=1e-10,
                                           atol=1e-12 * np.abs(s_static["von_mises"]).max())
    # the apexes were pushed down: compressive sigma_yy dominates just under them
    tip_pts = [np.flatnonzero(xdof == d)[0] for d in model.tips[:, 0]]
    assert np.all(s_static["stress_yy"][0, sdof[tip_pts]] < 0)

    from PIL import Image
    with Image.open(out / "animation.gif") as im:
        assert im.n_frames == TIMES.size


def test_export_in_process_returns_files(tmp_path, model, static_u):
    files = export_run(_run_dataset(static_u), CFG, tmp_path, model=model, name="run1")
    assert [p.name for p in files] == ["run1.h5", "run1.xdmf"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left over


@pytest.mark.parametrize("case", ["missing", "junk", "nofields", "noconfig"])
def test_export_bad_input_is_one_line_exit_2(tmp_path, case, static_u):
    path = tmp_path / "run.nc"
    if case == "junk":
        path.write_bytes(b"\x89HDF not really\x00\xff" * 10)
    elif case == "nofields":
        write_netcdf(xr.Dataset({"x": ("t", [1.0])}), path, CFG)
    elif case == "noconfig":
        xr.Dataset({"field_u": (("field_time", "dof"), np.zeros((1, 4)))}).to_netcdf(path, engine="h5netcdf")
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["export", str(path), "-o", str(tmp_path / "o")])
    lines = err.getvalue().strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "RUN.nc" in lines[0], lines
    if case == "nofields":
        assert "output.field_rate" in lines[0]


def test_export_of_a_real_dynamic_run(tmp_path):
    """The dynamic solver's own output (fields at output.field_rate) goes through export and animation."""
    dynamics = pytest.importorskip("ridgedyn.solvers.run", reason="dynamic solver not written yet")
    from ridgedyn.apps.animate import contact_states
    from ridgedyn.config import load_config

    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 3, "dynamic.duration": 1e-3,
                                                    "output.field_rate": 4000.0})
    ds = dynamics.run_dynamic(cfg, progress=False)
    run = write_netcdf(ds, tmp_path / "dyn.nc", cfg)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["export", str(run), "-o", str(tmp_path / "e"), "--animate"]) == 0
    model = build_model(cfg)
    codes, cdofs, names = contact_states(ds, model)
    assert codes is not None and codes.shape == (ds.sizes["field_time"], ds.sizes["contact"])
    np.testing.assert_allclose(model.fe.basis.doflocs[0, cdofs[:, 0]], ds["contact_x"].values)
    with meshio.xdmf.TimeSeriesReader(tmp_path / "e" / "fields.xdmf") as r:
        r.read_points_cells()
        assert r.num_steps == ds.sizes["field_time"]
        _, pd, _ = r.read_data(r.num_steps - 1)
    _, _, xdof, _ = node_maps(model, stress_operators(model, 8e4, 0.4)[1])
    np.testing.assert_array_equal(pd["displacement"][:, 1], ds["field_u"].values[-1, xdof + 1])
