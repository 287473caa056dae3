"""The contact band (mesh.contact_spacing / mesh.contact_band): spacing, conformity, quality, a resolved crest."""
import math

import numpy as np
import pytest

from ridgedyn.config import ConfigError, MeshConfig, load_config
from ridgedyn.fem.geometry import RidgeGeometry
from ridgedyn.fem.mesh import build_mesh, crest_band
from ridgedyn.fem.model import build_model
from ridgedyn.physics.indentation import indent, indent_to_force

ROUNDED = {"geometry.ridge_profile": "rounded", "geometry.tip_radius": 40e-6, "mesh.tip_refinement": 0}


def _top_spacing(model, halfwidth):
    """Distances between neighbouring top nodes that both lie in the band, shape (n,)."""
    loc = model.fe.basis.doflocs[:, model.top[:, 0]]
    inb = crest_band(loc[0], model.geometry, halfwidth)
    d = np.linalg.norm(np.diff(loc, axis=1), axis=0)
    return d[inb[1:] & inb[:-1]]


@pytest.mark.parametrize("profile, spacing, band, min_angle", [
    ("rounded", 6.25e-6, 60e-6, 18.0), ("rounded", 10e-6, 0.0, 18.0), ("flat", 12.5e-6, 0.0, 44.9),
    ("trapezoid", 6.25e-6, 80e-6, 13.0)])  # measured 25.4, 25.4, 45.0, 13.4: the summit-edge map shears the band
def test_band_spacing_meets_the_key_and_the_mesh_is_conforming(profile, spacing, band, min_angle):
    over = {**ROUNDED, "geometry.n_ridges": 3, "geometry.ridge_profile": profile, "mesh.contact_spacing": spacing,
            "mesh.contact_band": band}
    if profile == "flat":
        over["contact.nodes"] = "surface"
    m = build_model(load_config(overrides=over))
    d = _top_spacing(m, band)
    assert d.size > 20 and d.max() <= spacing * (1 + 1e-9)
    assert d.max() > spacing / 2.5      # not refined further than asked (one bisection below at most)
    mesh, g = m.skin.mesh, m.geometry
    # conforming: every boundary facet lies on the section's outer boundary (a hanging node would leave one inside)
    f = mesh.boundary_facets()
    p = mesh.p[:, mesh.facets[:, f]]                   # (2, 2, nf)
    tol = 1e-9 * g.width
    on_top = np.all(np.abs(p[1] - g.skin_thickness - g.top_height(p[0])) < 1e-6 * g.ridge_height, axis=0)
    on_side = np.all(np.abs(p[0]) < tol, axis=0) | np.all(np.abs(p[0] - g.width) < tol, axis=0)
    on_base = np.all(np.abs(p[1]) < tol, axis=0)
    assert np.all(on_top | on_side | on_base)
    # interior facets have two elements: Euler's formula for a disc V - E + F = 1
    assert mesh.nvertices - mesh.nfacets + mesh.nelements == 1
    assert m.skin.min_angle >= min_angle
    assert np.allclose(np.sort(mesh.p[0]), np.sort(g.width - mesh.p[0]), atol=tol)  # mirror symmetry kept


def test_rounded_min_angle_stays_bounded_under_refinement():
    """The vertical map onto the arc shears the refined crest: the minimum angle falls, then levels off."""
    g = RidgeGeometry(n_ridges=1, profile="rounded", tip_radius=40e-6)
    ang = np.array([build_mesh(g, MeshConfig(tip_refinement=0, contact_spacing=h, contact_band=40e-6)).min_angle
                    for h in (3.125e-6, 1.5625e-6, 0.78125e-6)])
    assert ang.min() > 18.0                                 # measured 22.0, 20.4, 19.6 deg
    steps = -np.diff(ang)
    assert np.all(steps > 0) and steps[1] < 0.6 * steps[0]  # geometric decrease (measured ratio 0.5): a bound exists


def test_key_off_keeps_todays_mesh():
    base = load_config(preset="dynamic", overrides={"geometry.n_ridges": 4})
    a = build_model(base).skin.mesh
    b = build_model(base.replace(**{"mesh.contact_band": 50e-6})).skin.mesh  # band without spacing: no effect
    assert np.array_equal(a.p, b.p) and np.array_equal(a.t, b.t)


def test_band_outside_the_ridges_is_refused():
    with pytest.raises(ConfigError, match="mesh.contact_spacing"):
        load_config(overrides={"mesh.contact_spacing": -1e-6})
    # a band narrower than every sampled point of the top is impossible only if negative; 0 means the whole top
    m = build_model(load_config(overrides={**ROUNDED, "geometry.n_ridges": 1, "mesh.contact_spacing": 20e-6,
                                           "mesh.contact_band": 1e-9}))
    assert m.fe.ndof > 0


LEVELS = (25e-6, 12.5e-6, 6.25e-6, 3.125e-6, 1.5625e-6)


@pytest.fixture(scope="module")
def crest_levels():
    out = []
    for h in LEVELS:
        m = build_model(load_config(overrides={**ROUNDED, "geometry.n_ridges": 1, "mesh.contact_spacing": h,
                                               "mesh.contact_band": 40e-6}))
        out.append(indent(m, 48e-6))
    return out


def test_crest_force_converges_at_a_fitted_rate(crest_levels):
    """A rounded crest (R = 40 um) pressed 48 um by a rigid flat: the force converges as h^p."""
    F = np.array([r.force for r in crest_levels])
    d = np.abs(np.diff(F))
    rate = np.polyfit(np.log(LEVELS[1:]), np.log(d), 1)[0]
    assert 1.5 < rate < 3.5                               # measured 2.2 (steps 1.3, 3.2, 2.0)
    assert abs(F[2] / F[-1] - 1) < 3e-3                   # 6.25 um spacing: measured 0.13 % from the finest
    assert all(r.active.sum() >= 3 for r in crest_levels)  # a patch of several nodes, from the load


def test_crest_patch_width_matches_hertz(crest_levels):
    """Finest level: patch half-width against Hertz's line contact a = sqrt(4 P R / (pi E*))."""
    r = crest_levels[-1]
    cfg = load_config()
    E = cfg.material.youngs_modulus / (1 - cfg.material.poissons_ratio ** 2)
    a_h = math.sqrt(4 * r.force / cfg.material.depth * 40e-6 / (math.pi * E))
    # measured 19.0 um against 20.1 um (-5.5 %): a/R = 0.5 and a ridge of finite size, not a half-space
    assert abs(r.halfwidth[0] / a_h - 1) < 0.08
    assert r.halfwidth[0] < 28e-6                         # still on the arc (tangent points at 28.3 um)


def test_indent_to_force_hits_the_load():
    m = build_model(load_config(overrides={**ROUNDED, "geometry.n_ridges": 2, "mesh.contact_spacing": 12.5e-6,
                                           "mesh.contact_band": 60e-6}))
    r = indent_to_force(m, 0.5)
    assert abs(r.force / 0.5 - 1) < 1e-4
    assert np.allclose(r.halfwidth[0], r.halfwidth[1], rtol=1e-9)  # symmetric ridges, same patch
