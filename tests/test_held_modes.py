"""Modes of the skin on its core with the contact held: the free limits, the core's bounce, the storage modulus."""
import numpy as np
import pytest
import scipy.sparse as sp

from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.physics import fluid_core
from ridgedyn.physics.held_modes import held_contact_frequencies
from ridgedyn.physics.viscoelastic import from_material
from ridgedyn.solvers.explicit.setup import contact_dofs


def _cfg(**kw):
    return load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, **kw})


@pytest.fixture(scope="module")
def model():
    return build_model(_cfg())


@pytest.mark.parametrize("core", ["rigid", "fluid"])
def test_nothing_held_in_displacement_control_is_ridgedyn_modes(model, core):
    """With no contact held and the core fixed, the held-contact modes are those of ``ridgedyn modes --lumped``."""
    cfg = _cfg(**{"core.model": core})
    ref = fluid_core.skin_modes(model, cfg.core, 5, lumped=True)
    f = held_contact_frequencies(model, cfg, np.zeros(0, int), 5)
    np.testing.assert_allclose(f, ref, rtol=1e-9)


def test_force_control_with_nothing_held_has_the_rigid_translation(model):
    cfg = _cfg(**{"core.model": "fluid", "loading.mode": "force"})
    f = held_contact_frequencies(model, cfg, np.zeros(0, int), 3)
    assert f[0] < 1e-3 * f[1]          # the core, the fluid and the skin translate together, unrestrained


def _bounce_error(model, bulk):
    cfg = _cfg(**{"core.model": "fluid", "loading.mode": "force", "core.fluid_bulk_modulus": bulk})
    cd = contact_dofs(model, "surface")
    f = held_contact_frequencies(model, cfg, cd[:, 1], 2)[0]
    area = float(model.geometry.width) * model.fe.depth
    kappa = bulk / fluid_core.layer_volume(area, cfg.core.fluid_thickness)
    bound = np.sqrt(kappa * area ** 2 / cfg.loading.core_mass) / (2 * np.pi)   # the core on the fluid spring alone
    return f, bound


def test_the_core_bounce_tends_to_the_fluid_spring_as_the_fluid_softens(model):
    """With every contact node held, the lowest mode is the core's mass on the fluid in series with the skin:
    below the fluid spring's ``sqrt(K_f A / (t_f m_c)) / 2 pi``, and approaching it in proportion to the
    fluid's share of the compliance (the error falls at rate 1 in the bulk modulus)."""
    bulks = np.array([1e3, 2e3, 4e3])
    errs = []
    for k in bulks:
        f, bound = _bounce_error(model, k)
        assert f < bound
        errs.append(1 - f / bound)
    rate = np.polyfit(np.log(bulks), np.log(errs), 1)[0]
    assert abs(rate - 1.0) < 0.01, (errs, rate)       # measured 0.997
    assert errs[0] < 0.004                                 # measured 0.0026


def test_the_storage_modulus_correction_is_the_eigen_solve_at_that_modulus(model):
    """A Prony skin's held modes, corrected by the Rayleigh quotient, agree with an eigen-solve of the stiffness
    scaled to the storage modulus at the corrected frequency."""
    cfg = load_config(preset="fingertip", overrides={"geometry.n_ridges": 2, "mesh.contact_spacing": 25e-6})
    m = build_model(cfg)
    series = from_material(cfg.material)
    cd = contact_dofs(m, "surface")
    held = cd[np.argsort(-m.fe.basis.doflocs[1, cd[:, 1]])[:20], 1]       # the 20 highest contact nodes
    f0 = held_contact_frequencies(m, cfg, held, 3)
    f = held_contact_frequencies(m, cfg, held, 3, series=series)
    for k in range(3):
        storage = float(series.complex_modulus(np.array([2 * np.pi * f[k]]))[0][0])
        ref = _scaled(m, cfg, held, storage, k + 1)[k]
        assert abs(f[k] / ref - 1) < 1e-6, (k, f[k], ref)      # measured 2e-8 (mode 1), 1e-12
        assert 0 < 1 - f[k] / f0[k] < 0.01        # the storage modulus lies just below E_0 at these frequencies


def _scaled(m, cfg, held, scale, n):
    from ridgedyn.physics.held_modes import active_reduction

    T, ma, col = active_reduction(m, True, cfg.loading.core_mass, True)
    Ka = sp.csr_matrix(T.T @ m.fe.K @ T) * scale
    dofs, w = fluid_core.volume_weights(m.fe)
    area = float(m.geometry.width) * m.fe.depth
    B = T.T @ np.bincount(dofs, weights=w, minlength=m.fe.ndof)
    B[col] = -area
    kappa = cfg.core.fluid_bulk_modulus / fluid_core.layer_volume(area, cfg.core.fluid_thickness)
    keep = np.setdiff1d(np.arange(ma.size), np.unique(sp.csr_matrix(T)[held].nonzero()[1]))
    return fluid_core.natural_frequencies(Ka, ma, keep, B, kappa, n)
