"""Build the modal system of a Config: reduction, modes, residual flexibility, step maps, contact operator."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import jax.numpy as jnp
import numpy as np
import scipy.sparse as sp

from ridgedyn.config import Config, ConfigError
from ridgedyn.physics.contact import FrictionLaw
from ridgedyn.physics.held_modes import active_reduction
from ridgedyn.config.derived import CONVERGED_MODAL_DT, DEFAULT_MODAL_SUBSTEPS, modal_substeps
from ridgedyn.physics.preflight import check_dynamic
from ridgedyn.physics.damping import rayleigh_coefficients
from ridgedyn.physics.viscoelastic import from_material
from ridgedyn.solvers.explicit.setup import check_surface_sampling, contact_areas, contact_dofs
from ridgedyn.fem.model import SkinModel, build_model
from ridgedyn.physics.sensors import apex_probes, base_sensor, base_y_dofs
from ridgedyn.physics.scan import make_load, scan_of
from ridgedyn.solvers.explicit.setup import fluid_layer, require_x64
from ridgedyn.physics.surfaces import make_surface

from ridgedyn.solvers.modal import contact
from ridgedyn.solvers.modal.basis import ModalBasis, build_basis, default_cache_dir
from ridgedyn.solvers.modal.creep import ResidualCreep
from ridgedyn.solvers.modal.stepping import OscillatorStep
from ridgedyn.solvers.modal.sampler import ModalSampler
from ridgedyn.solvers.modal.fluid import FluidCoupling
from ridgedyn.solvers.modal.system import ModalSystem
from ridgedyn.solvers.setup_base import SolverSetup


#: The contact force is held at its end-of-step value over each step. A first-order hold between the
#: step's end forces is exact for the bulk too, but with position-level contact constraints it is
#: unstable: in the quasi-static limit a mode's end displacement weighs the start force twice the end
#: force (h^2/3 against h^2/6), so enforcing the constraint gives f_{n+1} ~ -2 f_n.
HOLD = "constant"

#: the modal step when ``dynamic.modal_dt = 0`` is at most :data:`DEFAULT_DT` (s), the step the dt-convergence study in
#: docs/theory/modal.md found converged (halving it moves the band power by 0.2-1.5 %), and at least
#: :data:`DEFAULT_SUBSTEPS` steps a sample, rounded to divide the sample period. At the default 20 kHz both give
#: 6.25 us. Eight steps a sample alone gave 62.5 us at a 2 kHz sample rate and lost 32 % of the 60-500 Hz band
#: power of the default preset (against the 20 kHz record's 2 kHz block means, which the capped step reproduces to
#: 2e-15); the step is an accuracy limit of the contact events, not of the output.
DEFAULT_DT = CONVERGED_MODAL_DT   # 6.25e-6; a longer explicit modal_dt warns (ModalStepWarning)
DEFAULT_SUBSTEPS = DEFAULT_MODAL_SUBSTEPS
#: modal steps per output sample (:func:`ridgedyn.config.derived.modal_substeps`, shared with the preflight)
substeps = modal_substeps


@dataclass(frozen=True, eq=False)
class ModalSetup(SolverSetup):
    """The assembled modal problem of one configuration: :class:`SolverSetup`'s fields (``system`` a
    :class:`ModalSystem`; ``dt`` the modal step, ``dt_stable`` = inf: no stability limit; ``omega_max`` the highest
    retained mode), and:

    Attributes
    ----------
    basis : ModalBasis
    candidates : int (n,) contact-node indices that enter the contact solve.
    sampler : ModalSampler
    setup_seconds : float
        Wall time of :func:`build_modal_setup` (s); ``basis.setup_seconds`` the modes and residual part.
    """

    basis: ModalBasis
    candidates: np.ndarray
    sampler: ModalSampler
    setup_seconds: float = 0.0
    mass_scaling: None = None

    solver = "modal"

    @property
    def fluid_kappa(self) -> float:
        """``K_f / V`` (Pa/m^3) of a fluid core, 0 on a rigid one."""
        return float(self.system.fluid.kappa) if self.system.fluid is not None else 0.0


def _observation_rows(model, cd, base_y, patch, probes, T) -> sp.csr_matrix:
    fe = model.fe
    nd = fe.ndof
    K = sp.csr_matrix(fe.K)
    m = np.asarray(fe.M_lumped, float)
    nc = cd.shape[0]
    sel = lambda d: sp.csr_matrix((np.ones(len(d)), (np.arange(len(d)), d)), shape=(len(d), nd))  # noqa: E731

    def mass_row(d):
        return sp.csr_matrix((m[d], (np.zeros(len(d), int), d)), shape=(1, nd))

    ones = lambda d: sp.csr_matrix(np.ones((1, len(d))))  # noqa: E731
    rK = ones(base_y) @ K[base_y]
    pK = ones(patch.dofs) @ K[patch.dofs]
    pr_rows, pr_cols, pr_vals = [], [], []
    for p in range(probes.dofs.shape[0]):
        for c in range(3):
            pr_rows += [3 * p + c] * probes.dofs.shape[1]
            pr_cols += list(probes.dofs[p])
            pr_vals += list(probes.W[p, c])
    P = sp.csr_matrix((pr_vals, (pr_rows, pr_cols)), shape=(3 * probes.dofs.shape[0], nd))
    O = sp.vstack([sel(cd[:, 0]), sel(cd[:, 1]), rK, mass_row(base_y), pK, mass_row(patch.dofs), P,
                   sel(base_y[:1])]).tocsr()
    assert O.shape[0] == 2 * nc + 4 + 3 * probes.dofs.shape[0] + 1
    return sp.csr_matrix(O @ T)


def _stress_rows(nc: int, n_probe: int) -> np.ndarray:
    """(no,) bool: the observation rows (:func:`_observation_rows`) that follow the stress, not the displacement."""
    rows = np.zeros(2 * nc + 4 + 3 * n_probe + 1, bool)
    rows[[2 * nc, 2 * nc + 2]] = True              # base-y and base-sensor stiffness reactions
    rows[2 * nc + 4:2 * nc + 4 + 3 * n_probe] = True
    return rows


def build_modal_setup(cfg: Config, model: SkinModel | None = None, progress: bool = False) -> ModalSetup:
    """Assemble the modal system of ``cfg`` (modes from the cache when present; needs 64-bit JAX, see
    :func:`ridgedyn.enable_x64`).

    Raises
    ------
    ConfigError
        Whatever :func:`ridgedyn.physics.preflight.check_dynamic` refuses (checked first, before
        meshing: with the modal solver also a ``dynamic.modal_dt`` above the sample period, selective
        mass scaling, a sample rate far above the cutoff); a probe outside the slab; no contact node
        within ``dynamic.modal_reach``.
    """
    require_x64()
    t_start = time.perf_counter()
    check_dynamic(cfg)
    dyn = cfg.dynamic
    Ts = 1.0 / dyn.sample_rate
    model = model or build_model(cfg)
    fe = model.fe
    geo = model.geometry
    cd = contact_dofs(model, cfg.contact.nodes)
    check_surface_sampling(cfg, model, cd)
    locs = fe.basis.doflocs
    X0, Y0 = locs[0, cd[:, 0]], locs[1, cd[:, 1]]
    reach = dyn.modal_reach
    cand = np.nonzero(Y0 >= geo.apex_y - reach * (1 + 1e-9) - 1e-12)[0] if reach > 0 else np.arange(cd.shape[0])
    if cand.size == 0:  # pragma: no cover - the apex nodes are always within reach
        raise ConfigError(f"dynamic.modal_reach must be > 0 or 0 (every contact node), got {reach!r}")
    other = np.setdiff1d(np.arange(cd.shape[0]), cand)
    force = cfg.loading.mode == "force"
    fluid = cfg.core.model == "fluid"
    T, ma, core_col = active_reduction(model, force, cfg.loading.core_mass, fluid)
    na = ma.size
    act = -np.ones(fe.ndof, np.int64)
    rows_T, cols_T = sp.csr_matrix(T).nonzero()
    act[rows_T] = cols_T
    held_y = act[cd[cand, 1]] < 0
    if held_y.any():  # pragma: no cover - every reduction keeps the contact nodes' y-DOFs
        raise ConfigError(f"contact.nodes: {int(held_y.sum())} contact candidates have a fixed y-DOF, which the "
                          f"modal solver cannot put in contact; use dynamic.solver=explicit")
    held_x = act[cd[cand, 0]] < 0   # a side wall holds it (smooth skin on the fluid core): a zero load column
    idx = np.concatenate([act[cd[cand, 0]], act[cd[cand, 1]], [core_col] if force else []]).astype(np.int64)
    live = idx >= 0
    load = sp.csr_matrix((np.ones(int(live.sum())), (idx[live], np.arange(idx.size)[live])), shape=(na, idx.size + fluid))
    base_y = base_y_dofs(model)
    width = float(geo.width)
    layer = None
    if fluid:   # the fluid's load vector B = (b on the skin's inner face, -A on a moving core): p B
        minv = np.zeros(fe.ndof)
        minv[rows_T] = 1.0 / np.asarray(fe.M_lumped)[rows_T]
        layer, _, _ = fluid_layer(cfg, fe, minv, width, force)
        fl_rows = np.concatenate([act[np.asarray(layer.dofs)], [core_col] if force else []]).astype(np.int64)
        fl_vals = np.concatenate([np.asarray(layer.w), [-float(layer.area)] if force else []])
        load = load + sp.csr_matrix((fl_vals, (fl_rows, np.full(fl_rows.size, idx.size))), shape=load.shape)
    probes = apex_probes(model, dyn.probe_depth)
    patch = base_sensor(model, dyn.base_sensor_x * width, dyn.base_sensor_width)
    fr = cfg.output.field_rate
    field_every = 0
    if fr > 0:   # check_dynamic has refused a rate that does not divide the sample rate
        field_every = int(round(dyn.sample_rate / fr))
    obs = _observation_rows(model, cd, base_y, patch, probes, T)
    if fluid:   # the last row is the core's displacement: its own DOF in force mode, fixed otherwise
        obs = obs.tolil()
        obs[obs.shape[0] - 1, :] = 0.0
        if force:
            obs[obs.shape[0] - 1, core_col] = 1.0
        obs = obs.tocsr()
    shift = (2 * np.pi * 1e-3 * dyn.modal_cutoff) ** 2 if (force or fluid) else 0.0
    from ridgedyn._version import __version__

    cache = None
    if dyn.modal_cache:
        cache = default_cache_dir()
    basis = build_basis(fe.K, ma, T, load, obs, dyn.modal_cutoff, shift=shift, fields=field_every > 0,
                        cache_dir=cache, version=__version__, progress=progress)
    alpha, beta = rayleigh_coefficients(dyn.damping_ratio, dyn.damping_f1, dyn.damping_f2)
    n_sub = substeps(dyn.sample_rate, dyn.modal_dt)
    dt = Ts / n_sub
    omega = basis.omega
    series = from_material(cfg.material)
    stepper = OscillatorStep.build(omega, alpha + beta * omega ** 2, dt, HOLD, series)
    creep = ResidualCreep.build(series, dt)
    n = cand.size
    b1 = np.asarray(stepper.B1[:, 0])
    W_all = (basis.phi_L * b1) @ basis.phi_L.T + creep.gamma * basis.G    # step operator of every load (nL, nL)
    W_all = 0.5 * (W_all + W_all.T)
    W = W_all[:2 * n, :2 * n]
    coupling = None
    if fluid:
        coupling = FluidCoupling.build(W_all, 2 * n, float(layer.kappa), float(layer.volume))
        W = W - coupling.c * np.outer(W_all[:2 * n, -1], W_all[:2 * n, -1])
        W = 0.5 * (W + W.T)
    fr_ = cfg.friction
    f0 = fr_.reference_pressure * contact_areas(model, cd, cfg.contact.nodes)[cand] if fr_.pressure_exponent != 1.0 else 1.0
    law = FrictionLaw(fr_.mu_static, fr_.mu_kinetic, fr_.weakening_velocity, fr_.pressure_exponent, f0, cfg.contact.frame)
    nc = cd.shape[0]
    oy = nc + other
    system = ModalSystem(
        stepper, creep, jnp.asarray(omega), jnp.asarray(basis.phi_L), jnp.asarray(np.ascontiguousarray(basis.phi_L.T)),
        jnp.asarray(basis.G), jnp.asarray(W),
        jnp.asarray(cand), jnp.asarray(other), jnp.asarray(basis.obs_q[oy]), jnp.asarray(basis.obs_f[oy]),
        jnp.asarray(X0), jnp.asarray(Y0), float(geo.apex_y), float(dt), make_surface(cfg.surface), scan_of(cfg),
        make_load(cfg.loading), law, float(dyn.blowup_factor), coupling, force, float(dyn.modal_tol),
        int(dyn.modal_max_iter), n_sub, jnp.asarray(np.where(held_x, 0.0, 1.0)) if held_x.any() else None,
        float(cfg.loading.normal_force if force else cfg.loading.indentation / max(float(np.max(np.diag(W)[n:])), 1e-300)),
        contact.INVERSE_DTYPES[dyn.modal_inverse], int(np.ceil(dyn.modal_contact_slots * n)))
    sampler = ModalSampler.from_rows(basis.obs_q, basis.obs_f, _stress_rows(nc, int(probes.dofs.shape[0])),
                                     width * fe.depth, patch.area, alpha, beta, basis.field_q, basis.field_f,
                                     int(probes.dofs.shape[0]))
    n_samples = max(1, int(round(dyn.duration / Ts)))
    return ModalSetup(cfg, system, model, cd, float(dt), math.inf, float(omega.max(initial=0.0)), float(alpha),
                      float(beta), n_sub, n_samples, base_y, width * fe.depth, probes, patch, field_every, basis,
                      cand, sampler, time.perf_counter() - t_start)
