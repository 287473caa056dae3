"""Conforming triangulation of the ridged skin, with local refinement at the apexes.

The construction exploits the thesis's dimensions: the ridge half-width is a
natural grid spacing. A coarse grid of ``ridge_period/2`` columns (rows of
about the same height) is built for the left half of the section, each ridge
is two right triangles on top of it, the mesh is refined uniformly down to
``mesh.size`` and locally around each apex with scikit-fem's conforming
adaptive refinement, and finally mirrored about the centre line. Mirror
symmetry is therefore exact, and every apex is a mesh vertex by construction.
The ``rounded`` profile is obtained by mapping the ridge nodes vertically onto
the filleted profile after refinement. The ``trapezoid`` profile first maps x
piecewise linearly within each half ridge so that the vertex line nearest the
summit edge lands on it (the corner is a vertex at every refinement level),
then maps the ridge nodes vertically onto the flat-topped profile.

With ``mesh.contact_spacing > 0`` a band of the top surface (``mesh.contact_band`` either
side of each apex axis, or the whole top) is refined further, by the same conforming
adaptive refinement, until neighbouring P2 nodes on it are at most ``contact_spacing``
apart in the final (profile-mapped) geometry; the element size grows away from the band at
a bounded rate (:data:`BAND_GRADING`), so the mesh stays conforming and of bounded quality.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from skfem import MeshTri

from ridgedyn.config import ConfigError, MeshConfig
from ridgedyn.fem.geometry import RidgeGeometry


@dataclass(frozen=True)
class SkinMesh:
    """A ridged-skin mesh with its named sets.

    Attributes
    ----------
    mesh : skfem.MeshTri
        Linear triangulation; boundaries ``base``, ``left``, ``right``, ``top``.
    geometry : RidgeGeometry
    apex_nodes : ndarray of int, shape (n_ridges,)
        Vertex index of each ridge apex, left to right (for flat skin: the top
        vertex above each ridge centre).
    """

    mesh: MeshTri
    geometry: RidgeGeometry
    apex_nodes: np.ndarray

    @property
    def min_angle(self) -> float:
        """Smallest interior angle over all triangles (degrees)."""
        return float(triangle_angles(self.mesh).min())

    @property
    def h_min(self) -> float:
        """Shortest edge (m)."""
        return float(edge_lengths(self.mesh).min())

    @property
    def h_max(self) -> float:
        """Longest edge (m)."""
        return float(edge_lengths(self.mesh).max())

    def quality(self) -> dict:
        """Summary of the mesh: counts, edge lengths (m), minimum angle (deg)."""
        return dict(vertices=int(self.mesh.nvertices), elements=int(self.mesh.nelements),
                    h_min=self.h_min, h_max=self.h_max, min_angle_deg=self.min_angle)


def edge_lengths(mesh: MeshTri) -> np.ndarray:
    """Length of every edge (m), shape ``(n_edges,)``."""
    p = mesh.p[:, mesh.facets]
    return np.linalg.norm(p[:, 1] - p[:, 0], axis=0)


def triangle_angles(mesh: MeshTri) -> np.ndarray:
    """Interior angles (degrees), shape ``(3, n_elements)``."""
    p = mesh.p[:, mesh.t]  # (2, 3, nel)
    out = []
    for i in range(3):
        a = p[:, (i + 1) % 3] - p[:, i]
        b = p[:, (i + 2) % 3] - p[:, i]
        cos = np.sum(a * b, axis=0) / (np.linalg.norm(a, axis=0) * np.linalg.norm(b, axis=0))
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.array(out)


def _coarse_half(g: RidgeGeometry) -> MeshTri:
    """Coarse grid of the left half: columns of ridge_period/2, ridges as two right triangles."""
    nx = g.n_ridges                     # half-width = n_ridges * (w/2)
    dx = g.ridge_period / 2
    ny = max(1, round(g.skin_thickness / dx))
    xs = np.arange(nx + 1) * dx
    ys = np.linspace(0.0, g.skin_thickness, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    pts = [np.vstack([X.ravel(), Y.ravel()])]
    idx = lambda i, j: i * (nx + 1) + j  # row i, column j
    tris = []
    for i in range(ny):
        for j in range(nx):
            a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)
            if (i + j) % 2 == 0:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    if g.profile != "flat":
        top = ny
        apex = []
        for k in range((nx + 1) // 2):
            apex.append(((2 * k + 1) * dx, g.skin_thickness + g.ridge_height))
        base = (ny + 1) * (nx + 1)
        pts.append(np.array(apex).T)
        for j in range(nx):
            k = j // 2
            ap = base + k
            if j % 2 == 0:
                tris.append((idx(top, j), idx(top, j + 1), ap))
            else:
                tris.append((idx(top, j), idx(top, j + 1), ap))
    p = np.hstack(pts)
    return MeshTri(p, np.ascontiguousarray(np.array(tris, dtype=np.int64).T))   # skfem copies (and logs) otherwise


def _mirror_join(m: MeshTri) -> MeshTri:
    """Join ``m`` with its mirror image about its right edge ``x = max(x)``.

    skfem's ``MeshTri.__add__`` merges duplicate nodes after rounding the
    coordinates to a fixed number of decimals, which moves micrometre-scale
    nodes by nanometres; here the shared nodes are matched exactly instead
    (mirroring leaves ``x = c`` bit-identical).
    """
    c = m.p[0].max()
    on_line = np.nonzero(m.p[0] == c)[0]
    n = m.nvertices
    new_index = np.arange(n) + n
    new_index[on_line] = on_line
    keep = np.setdiff1d(np.arange(n), on_line)
    new_index[keep] = n + np.arange(keep.size)
    pr = np.vstack([2 * c - m.p[0, keep], m.p[1, keep]])
    t_right = new_index[m.t][::-1]  # reversed vertex order keeps the orientation positive
    return MeshTri(np.hstack([m.p, pr]), np.hstack([m.t, t_right]))


def _summit_grid_line(g: RidgeGeometry, spacing: float) -> float:
    """Distance (m) from the apex axis of the vertex line that :func:`summit_edge_map` moves onto the summit edge."""
    half = g.ridge_period / 2
    n = round(half / spacing)
    if n < 2:
        raise ConfigError(f"mesh.size must be in (0, {half:.4g}) (ridge_period/2) for the trapezoid profile, "
                          f"got a grid spacing of {spacing:.4g}")
    if g.top_width < spacing * (1 - 1e-9):
        raise ConfigError(f"geometry.top_width must be in [{spacing:.4g}, {g.ridge_period:.4g}) (at least one element "
                          f"at this mesh.size), got {g.top_width!r}")
    return min(max(round(g.top_width / 2 / spacing), 1), n - 1) * spacing


def _refinement_centres(g: RidgeGeometry, spacing: float) -> np.ndarray:
    """Points (2, n) of the left-half mesh, before any profile map, around which ``mesh.tip_refinement`` refines.

    The apexes (where a point load is singular), or for the trapezoid profile the two summit
    edges of each ridge (where the contact-edge singularity sits).
    """
    apex_x = g.apex_x[: (g.n_ridges + 1) // 2]
    top = g.skin_thickness + (0.0 if g.profile == "flat" else g.ridge_height)
    if g.profile != "trapezoid":
        return np.vstack([apex_x, np.full_like(apex_x, top)])
    xg = _summit_grid_line(g, spacing)
    x = np.concatenate([apex_x - xg, apex_x + xg])
    return np.vstack([x, np.full_like(x, top - g.ridge_height * xg / (g.ridge_period / 2))])


def summit_edge_map(x: np.ndarray, g: RidgeGeometry, spacing: float) -> np.ndarray:
    """Move the vertex line nearest each summit edge of the trapezoid profile onto it.

    Within each half ridge ``0 <= xi <= w/2`` (``xi`` the distance from the apex axis) the map
    is piecewise linear: ``[0, x_g] -> [0, a]`` and ``[x_g, w/2] -> [a, w/2]``, with
    ``a = top_width/2`` and ``x_g`` the multiple of the grid ``spacing`` nearest ``a``. Apexes,
    ridge roots and the section's edges stay put, so the map is continuous and keeps the mesh
    conforming and mirror-symmetric.

    Parameters
    ----------
    x : ndarray
        Node abscissae (m), any shape.
    g : RidgeGeometry
        A ``trapezoid`` profile.
    spacing : float
        Vertex spacing (m) of the uniformly refined grid.

    Raises
    ------
    ConfigError
        The grid has no interior vertex line in a half ridge (``mesh.size >= ridge_period/2``) or the
        summit is narrower than one grid spacing.
    """
    w, a = g.ridge_period, g.top_width / 2
    half = w / 2
    xg = _summit_grid_line(g, spacing)
    axis = (np.floor(x / w) + 0.5) * w
    xi = np.abs(x - axis)
    mapped = np.where(xi <= xg, xi * (a / xg), a + (xi - xg) * (half - a) / (half - xg))
    return axis + np.sign(x - axis) * mapped


def refinement_levels(g: RidgeGeometry, size: float) -> int:
    """Uniform refinement passes of the ``ridge_period/2`` grid until its spacing is at most ``size`` (m)."""
    return max(0, math.ceil(math.log2(g.ridge_period / 2) - math.log2(size) - 1e-9))  # no overflow for tiny sizes


#: Triangles a local refinement pass adds around one centre, as a function of ``rho = r / h`` (radius of
#: the pass over the local grid spacing; both halve each pass): fitted to meshes of the triangle and
#: trapezoid profiles for rho in [0.2, 16] (tests/test_preflight.py checks the DOF estimate).
_ADDED_PER_CENTRE = (16.0, 8.0, 4.5)


def estimate_dofs(g: RidgeGeometry, config: MeshConfig) -> float:
    """Number of DOFs :func:`build_mesh` + P2 assembly will give, estimated without meshing.

    The uniform part is exact: ``T0 = 2 (2 nx ny + nx_ridges) 4**levels`` triangles (coarse grid of the
    two halves, refined ``levels`` times). Each local refinement pass adds about
    ``16 + 8 rho + 4.5 rho**2`` triangles per refinement centre (``rho`` = pass radius / local grid
    spacing), at most quadrupling the mesh. P2 vector DOFs are ``2 (V + E) = 2 (2 T + E_boundary + 1)``
    (Euler's formula), with ``E_boundary`` from the section's perimeter over the grid spacing.
    Within a factor 1.5 of the real count on the meshes tested; a float, so that absurd inputs
    (``mesh.size = 1e-30``) give a huge finite number instead of an overflow.

    Parameters
    ----------
    g : RidgeGeometry
    config : MeshConfig

    Returns
    -------
    float
        Estimated DOF count.
    """
    nx = g.n_ridges
    dx = g.ridge_period / 2
    ny = max(1, round(g.skin_thickness / dx))
    coarse = 2 * nx * ny + (0 if g.profile == "flat" else nx)
    levels = min(refinement_levels(g, config.size), 400)  # 4**400: far above any limit, still a finite float
    spacing = dx / 2.0 ** levels
    tris = 2.0 * coarse * 4.0 ** levels
    centres = 2 * ((nx + 1) // 2) * (2 if g.profile == "trapezoid" else 1)
    a, b, c = _ADDED_PER_CENTRE
    rho = config.tip_refinement_radius / spacing
    for _ in range(config.tip_refinement):
        tris = min(tris + centres * (a + b * rho + c * rho ** 2), 4.0 * tris)
    boundary = 2.0 * (g.width + g.skin_thickness) / spacing
    dofs = 2.0 * (2.0 * tris + boundary + 1.0)
    if config.contact_spacing > 0:
        # a lower bound for the contact band: the P2 nodes along the band's surface alone (the graded
        # layers below it add more), enough to refuse absurd spacings before meshing
        band = g.width if config.contact_band == 0 else min(g.width, 2.0 * config.contact_band * g.n_ridges)
        dofs += 2.0 * band / config.contact_spacing
    return dofs


#: Measured peak memory of meshing, P2 assembly and the shift-invert modes solve, per DOF (bytes; 5.3 kB at
#: 2e5 DOFs, 5.8 kB at 5e4).
BYTES_PER_DOF = 5.3e3


def check_mesh_size(g: RidgeGeometry, config: MeshConfig) -> float:
    """Refuse (before meshing) a mesh that cannot be built or whose estimated DOF count exceeds ``config.max_dofs``.

    Returns
    -------
    float
        The estimated DOF count (:func:`estimate_dofs`).

    Raises
    ------
    ConfigError
        Naming ``mesh.size``, the estimate, the limit, the coarsest size that fits and how to raise the limit.
    """
    check_grid(g, config)
    n = estimate_dofs(g, config)
    limit = config.max_dofs
    if n <= limit:
        return n
    half = g.ridge_period / 2
    fits = None
    for level in range(min(refinement_levels(g, config.size), 400) - 1, -1, -1):
        size = half / 2.0 ** level
        if estimate_dofs(g, dataclasses.replace(config, size=size)) <= limit:
            fits = size
            break
    hint = (f"a mesh.size of at least {fits:.3g} m fits" if fits is not None else
            "no mesh.size fits with this geometry.n_ridges and mesh.tip_refinement")
    raise ConfigError(
        f"mesh.size = {config.size:.3g} m (geometry.n_ridges = {g.n_ridges}, mesh.tip_refinement = "
        f"{config.tip_refinement}"
        + (f", mesh.contact_spacing = {config.contact_spacing:.3g} m" if config.contact_spacing > 0 else "")
        + f") gives an estimated {n:.3g} DOFs, above mesh.max_dofs = {limit} "
        f"(about {n * BYTES_PER_DOF / 2**30:.3g} GiB); {hint}, or raise the limit with --set mesh.max_dofs=N "
        f"on a machine with about {BYTES_PER_DOF / 1e3:.1f} kB of memory per DOF")


def check_grid(g: RidgeGeometry, config: MeshConfig) -> None:
    """Raise :class:`ConfigError` where the profile cannot be meshed at ``config.size`` (before meshing)."""
    if g.profile == "trapezoid":
        _summit_grid_line(g, (g.ridge_period / 2) / 2.0 ** min(refinement_levels(g, config.size), 400))


#: growth of the target edge length with distance from the refined contact band (dimensionless;
#: h_target(d) = 2 contact_spacing + BAND_GRADING d)
BAND_GRADING = 0.5


def profile_map(p: np.ndarray, g: RidgeGeometry, spacing: float) -> np.ndarray:
    """Map points of the triangle-profile construction mesh onto ``g``'s profile, shape (2, n) -> (2, n).

    Ridge points move vertically (the apex stays on its axis); the trapezoid profile first moves
    x by :func:`summit_edge_map`. The identity for the ``triangle`` and ``flat`` profiles.
    """
    p = np.array(p, dtype=float, copy=True)
    if g.profile in ("rounded", "trapezoid"):
        ridge = p[1] > g.skin_thickness
        tri = RidgeGeometry(g.n_ridges, g.ridge_period, g.ridge_height, g.skin_thickness, "triangle").top_height(p[0, ridge])
        if g.profile == "trapezoid":
            p[0] = summit_edge_map(p[0], g, spacing)
        p[1, ridge] = g.skin_thickness + (p[1, ridge] - g.skin_thickness) * g.top_height(p[0, ridge]) / tri
    return p


def crest_band(x: np.ndarray, g: RidgeGeometry, halfwidth: float) -> np.ndarray:
    """Boolean mask, shape as ``x``: within ``halfwidth`` of the nearest apex axis (everything when ``halfwidth`` is 0)."""
    x = np.asarray(x, dtype=float)
    if halfwidth <= 0:
        return np.ones(x.shape, dtype=bool)
    xi = np.abs(np.mod(x, g.ridge_period) - g.ridge_period / 2)
    return xi <= halfwidth * (1 + 1e-9)


def _top_facets(m: MeshTri, g: RidgeGeometry) -> np.ndarray:
    """Boundary facets of the construction mesh ``m`` that lie on the skin's top surface."""
    f = m.boundary_facets()
    tri = RidgeGeometry(g.n_ridges, g.ridge_period, g.ridge_height, g.skin_thickness,
                        "flat" if g.profile == "flat" else "triangle")
    tol = 1e-9 * g.ridge_period
    on = [np.abs(m.p[1, m.facets[k, f]] - g.skin_thickness - tri.top_height(m.p[0, m.facets[k, f]])) < tol
          for k in (0, 1)]
    return f[on[0] & on[1]]


def _refine_band(m: MeshTri, g: RidgeGeometry, spacing: float, node_spacing: float, halfwidth: float,
                 max_passes: int = 30) -> MeshTri:
    """Refine the construction mesh ``m`` until the band's top facets are at most ``2 node_spacing`` long.

    The target edge length is ``2 node_spacing + BAND_GRADING * d`` at distance ``d`` from the band's
    surface, both measured in the final (profile-mapped) geometry; every element longer than its
    target is refined (red-green-blue, conforming) until none is.
    """
    from scipy.spatial import cKDTree

    target = 2.0 * node_spacing
    for _ in range(max_passes):
        q = profile_map(m.p, g, spacing)
        top = _top_facets(m, g)
        a, b = q[:, m.facets[0, top]], q[:, m.facets[1, top]]
        # the band's surface, sampled finely enough that the distance error is below target/4
        n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=0) / (target / 4)).astype(int))
        pts = np.hstack([a[:, i:i + 1] + (b - a)[:, i:i + 1] * (np.arange(k + 1) / k) for i, k in enumerate(n)])
        pts = pts[:, crest_band(pts[0], g, halfwidth)]
        if not pts.size:
            raise ConfigError(f"mesh.contact_band must be 0 or cover part of a ridge (in (0, {g.ridge_period / 2:.4g}]), "
                              f"got {halfwidth!r}")
        tree = cKDTree(pts.T)
        qt = q[:, m.t]                                   # (2, 3, nel)
        centre = qt.mean(axis=1)
        d, _ = tree.query(centre.T)
        h = np.max(np.linalg.norm(qt - np.roll(qt, 1, axis=1), axis=0), axis=0)
        # distance from the band of the element's nearest point, bounded below by centre distance - h
        d = np.maximum(d - h, 0.0)
        marked = np.nonzero(h > (target + BAND_GRADING * d) * (1 + 1e-9))[0]
        if not marked.size:
            return m
        m = m.refined(marked)
    raise RuntimeError("contact-band refinement did not terminate")  # pragma: no cover - the target is reachable


def build_mesh(geometry: RidgeGeometry, config: MeshConfig | None = None) -> SkinMesh:
    """Build the ridged-skin mesh.

    Parameters
    ----------
    geometry : RidgeGeometry
    config : MeshConfig, optional
        ``size`` (m): uniform refinement until the grid spacing is at most this;
        ``tip_refinement`` passes of local refinement of the elements touching a
        disc of radius ``tip_refinement_radius / 2**pass`` around each apex (for the
        ``trapezoid`` profile: around each summit edge); ``contact_spacing`` (m, 0 = off):
        refine the band ``contact_band`` either side of each apex axis (0: the whole top)
        until its P2 nodes are at most this far apart (:func:`_refine_band`).

    Returns
    -------
    SkinMesh

    Raises
    ------
    ConfigError
        The estimated DOF count exceeds ``config.max_dofs`` or the profile cannot be meshed at this size.
    """
    config = config or MeshConfig()
    g = geometry
    check_mesh_size(g, config)
    m = _coarse_half(g)
    levels = refinement_levels(g, config.size)
    if levels:
        m = m.refined(levels)
    spacing = (g.ridge_period / 2) / 2 ** levels
    centres = _refinement_centres(g, spacing)
    for k in range(config.tip_refinement):
        r = config.tip_refinement_radius / 2 ** k
        d = np.min(np.hypot(m.p[0][:, None] - centres[0][None, :], m.p[1][:, None] - centres[1][None, :]), axis=1)
        marked = np.nonzero(np.any(d[m.t] < r, axis=0))[0]
        if marked.size:
            m = m.refined(marked)
    if config.contact_spacing > 0:
        m = _refine_band(m, g, spacing, config.contact_spacing, config.contact_band)
    full = _mirror_join(m)
    full = MeshTri(profile_map(full.p, g, spacing), full.t)
    tol = 1e-9 * g.width
    full = full.with_boundaries({
        "base": lambda x: np.abs(x[1]) < tol,
        "left": lambda x: np.abs(x[0]) < tol,
        "right": lambda x: np.abs(x[0] - g.width) < tol,
    })
    named = np.concatenate([full.boundaries[n] for n in ("base", "left", "right")])
    top = np.setdiff1d(full.boundary_facets(), named)
    full = full.with_boundaries({"top": top})
    apex_nodes = np.array([int(np.argmin(np.hypot(full.p[0] - x, full.p[1] - g.apex_y))) for x in g.apex_x])
    if not np.allclose(full.p[:, apex_nodes], np.vstack([g.apex_x, np.full(g.n_ridges, g.apex_y)]), atol=tol):
        raise RuntimeError("mesh construction lost an apex node")  # pragma: no cover - construction invariant
    return SkinMesh(full, g, apex_nodes)
