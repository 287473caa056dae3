"""Dynamic set-up: the explicit system (operator, masses, damping, time step, contact, sensors) built from a Config, and the in-loop sampler."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ridgedyn.config import Config, ConfigError
from ridgedyn.physics.contact import FrictionLaw
from ridgedyn.physics.damping import choose_time_step, rayleigh_coefficients, stable_time_step
from ridgedyn.fem.assembly import element_stiffness, max_angular_frequency
from ridgedyn.solvers.explicit.mass_scaling import MassScaling, scale_to_time_step
from ridgedyn.solvers.explicit.integrator import (ElementOperator, ExplicitSystem, State)
from ridgedyn.fem.model import SkinModel, build_model
from ridgedyn.physics import fluid_core, viscoelastic
from ridgedyn.physics.sensors import apex_probes, base_sensor, base_y_dofs
from ridgedyn.physics.preflight import check_dynamic, check_mesh, check_time_step
from ridgedyn.physics.scan import make_load, scan_of
from ridgedyn.physics.surfaces import make_surface, shortest_wavelength
from ridgedyn.solvers.setup_base import SolverSetup



def require_x64() -> None:
    """Raise unless JAX computes in 64-bit floats (the explicit solver's energy balance needs them)."""
    if not jax.config.jax_enable_x64:
        raise RuntimeError("ridgedyn's explicit dynamics needs 64-bit JAX: call ridgedyn.enable_x64() (or set the "
                           "environment variable JAX_ENABLE_X64=1) before creating any JAX array")


@dataclass(frozen=True, eq=False)
class DynamicSetup(SolverSetup):
    """The assembled explicit problem of one configuration: :class:`SolverSetup`'s fields (``system`` an
    :class:`ExplicitSystem`; ``dt_stable`` the stable limit with damping, ``omega_max`` that of ``M^-1 K``), and:

    Attributes
    ----------
    mass_scaling : MassScaling or None
        Selective mass scaling applied (``dynamic.mass_scaling_dt > 0``).
    free : int array
        Unconstrained DOFs (all but the base for a rigid base; all but the side x-DOFs on a fluid core).
    prony : PronySeries or None
        The skin's relaxation function (``material.model = 'prony'``).
    fluid_b, fluid_kappa : (ndof,) array and float, or None and 0
        The fluid core's volume vector ``b`` (m^2) and ``kappa = K_f / V`` (Pa/m^3): it adds
        ``kappa b b^T`` to ``K`` (displacement control: core fixed).
    """

    mass_scaling: MassScaling | None = None
    free: np.ndarray | None = None
    prony: viscoelastic.PronySeries | None = None
    fluid_b: np.ndarray | None = None
    fluid_kappa: float = 0.0


def element_operator(fe) -> ElementOperator:
    """Element stiffness matrices of ``fe`` (same form and Lame parameters as ``fe.K``)."""
    return ElementOperator.from_elements(element_stiffness(fe), fe.basis.element_dofs.T.astype(np.int64))


def contact_dofs(model: SkinModel, nodes: str) -> np.ndarray:
    """(x, y) DOFs of the contact nodes: every node of the apex patches (``tips``) or of the top (``surface``)."""
    if nodes == "surface":
        return np.asarray(model.top, dtype=np.int64)
    d = np.concatenate([np.asarray(p, dtype=np.int64) for p in model.tip_patches])
    d = np.unique(d, axis=0)
    return d[np.argsort(model.fe.basis.doflocs[0, d[:, 0]])]


def contact_areas(model: SkinModel, cd: np.ndarray, nodes: str) -> np.ndarray:
    """Tributary contact area (m^2) of each contact node, shape (nc,): the node's share of a uniform pressure.

    ``"surface"``: the consistent load weights of a uniform vertical pressure on the top,
    ``depth * integral of N_i |n_y| ds`` over the top facets (P2: 1/6, 2/3, 1/6 of each facet's
    horizontal projection), which sum to the section width times the depth. ``"tips"``: each
    ridge's period times the depth, shared equally by the nodes of its apex patch (the tip
    carries its ridge's load, so ``p`` is the ridge-average pressure).
    """
    fe = model.fe
    if nodes == "surface":
        from skfem import ElementTriP2, ElementVector, FacetBasis, LinearForm, asm

        fb = FacetBasis(fe.mesh, ElementVector(ElementTriP2()), facets=fe.mesh.boundaries["top"])
        w = asm(LinearForm(lambda v, p: v[1] * abs(p.n[1])), fb)
        return fe.depth * np.asarray(w)[cd[:, 1]]
    g = model.geometry
    ridge = np.floor(fe.basis.doflocs[0, cd[:, 0]] / g.ridge_period)
    _, which, counts = np.unique(ridge, return_inverse=True, return_counts=True)
    share = counts[which].astype(float)
    return fe.depth * g.ridge_period / share


#: largest added-mass fraction that selective mass scaling may bring (beyond it the skin is another body)
MAX_ADDED_MASS = 0.25


#: contact nodes per shortest surface wavelength below which :class:`SurfaceSamplingWarning` is issued
MIN_NODES_PER_WAVELENGTH = 8


class SurfaceSamplingWarning(UserWarning):
    """The contact nodes sample the surface too coarsely for mesh-converged spectra."""


def summit_node_spacing(model: SkinModel, cd: np.ndarray, band: float | None = None) -> float | None:
    """Largest gap (m) between neighbouring contact nodes on the same summit, or None for point contacts.

    Parameters
    ----------
    model : SkinModel
    cd : int array (nc, 2)
        Contact (x, y) DOFs.
    band : float, optional
        Half-width (m) of the refined contact band (``mesh.contact_band``; 0 = the whole top) when the
        mesh has one (``mesh.contact_spacing > 0``): the gaps are then taken over the band, where the
        rounded crests touch, instead of over the flat summit level.
    """
    from ridgedyn.fem.mesh import crest_band

    g = model.geometry
    x, y = model.fe.basis.doflocs[0, cd[:, 0]], model.fe.basis.doflocs[1, cd[:, 1]]
    if band is not None:
        on = crest_band(x, g, band)
    else:
        on = y >= g.apex_y - 1e-9 * g.ridge_height
    ridge = np.floor(x[on] / g.ridge_period) if g.profile != "flat" or band is None else np.zeros(int(on.sum()))
    gaps = [np.diff(np.sort(x[on][ridge == r])) for r in np.unique(ridge)]
    gaps = np.concatenate(gaps) if gaps else np.empty(0)
    return float(gaps.max()) if gaps.size else None


def check_surface_sampling(cfg: Config, model: SkinModel, cd: np.ndarray) -> float | None:
    """Contact nodes per shortest surface wavelength (None when not applicable); warns below the minimum.

    Node-based contact on a flat summit (or smooth skin) samples the surface at the contact
    nodes, so the summit's net force is a quadrature of the profile over the summit: below two
    nodes per wavelength it aliases (smooth skin then shows a spurious line at v/(2h)). The
    60-500 Hz band was verified mesh-converged at :data:`MIN_NODES_PER_WAVELENGTH` (docs/convergence.md,
    slow study), which is the resolution asked for. Point contacts (sharp apexes) sample one
    point per ridge and are not checked.
    """
    band = cfg.mesh.contact_band if cfg.mesh.contact_spacing > 0 else None
    lam, h = shortest_wavelength(cfg.surface), summit_node_spacing(model, cd, band)
    if lam is None or h is None:
        return None
    n = lam / h
    if n < MIN_NODES_PER_WAVELENGTH * (1 - 1e-6):
        warnings.warn(f"the surface's shortest wavelength ({lam * 1e6:.4g} um) spans {n:.1f} contact-node spacings "
                      f"({h * 1e6:.4g} um); mesh convergence was verified from {MIN_NODES_PER_WAVELENGTH}: lower "
                      f"mesh.size or raise the wavelength (surface.wavelength / surface.lambda_min)",
                      SurfaceSamplingWarning, stacklevel=3)
    return n


def build_setup(cfg: Config, model: SkinModel | None = None) -> DynamicSetup:
    """Assemble the explicit system of ``cfg`` (mesh, masses, damping, time step, contact, sensors).

    Raises
    ------
    ConfigError
        Whatever :func:`ridgedyn.physics.preflight.check_dynamic` refuses (checked first, before
        meshing); a user ``dynamic.dt`` above the stable limit; a ``dynamic.sample_rate`` forcing the
        step more than ten times below the stable one (:func:`~ridgedyn.physics.preflight.check_time_step`).
    RuntimeError
        JAX is not in 64-bit mode (:func:`ridgedyn.enable_x64`).
    """
    require_x64()
    if model is None:
        check_mesh(cfg)
    check_dynamic(cfg)
    model = model or build_model(cfg)
    fe = model.fe
    dyn = cfg.dynamic
    fluid = cfg.core.model == "fluid"
    free = np.setdiff1d(np.arange(fe.ndof), fluid_core.fixed_dofs(model)) if fluid else model.free
    cd = contact_dofs(model, cfg.contact.nodes)
    check_surface_sampling(cfg, model, cd)
    alpha, beta = rayleigh_coefficients(dyn.damping_ratio, dyn.damping_f1, dyn.damping_f2)
    if dyn.mass_scaling_dt > 0:
        scaling = scale_to_time_step(fe, free, dyn.mass_scaling_dt)
        if scaling.added_mass_fraction > MAX_ADDED_MASS:
            dt0 = 2.0 / scaling.omega_unscaled
            raise ConfigError(
                f"dynamic.mass_scaling_dt = {dyn.mass_scaling_dt:.4g} s would add {scaling.added_mass_fraction:.0%} "
                f"to the skin's mass (allowed: up to {MAX_ADDED_MASS:.0%}); choose a value in [0, a few x "
                f"{dt0:.3g} s] (this mesh's undamped stable step) and check the band of interest")
        m, omega_max = scaling.m, scaling.omega_max
    else:
        scaling = None
        m = np.array(fe.M_lumped, dtype=float)
        omega_max = max_angular_frequency(fe.K, m, free)
    dt_stable = stable_time_step(omega_max, alpha, beta)
    check_time_step(cfg, dt_stable)
    T = 1.0 / dyn.sample_rate
    dt, n_sub = choose_time_step(dyn.dt, dt_stable, dyn.safety, T)
    n_samples = max(1, int(round(dyn.duration / T)))
    base_y = base_y_dofs(model)
    force = cfg.loading.mode == "force"
    minv = np.zeros_like(m)
    minv[free] = 1.0 / m[free]
    core = np.zeros_like(m)
    core_mass = 0.0
    width = float(model.geometry.width)
    layer = fluid_b = None
    kappa = 0.0
    if fluid:
        layer, fluid_b, kappa = fluid_layer(cfg, fe, minv, width, force)
        core_mass = cfg.loading.core_mass if force else 0.0
    elif force:
        core[base_y] = 1.0
        core_mass = cfg.loading.core_mass + float(m[base_y].sum())
    prony = viscoelastic.from_material(cfg.material)
    visco = viscoelastic.operator(prony) if prony is not None else None
    geo = model.geometry
    locs = fe.basis.doflocs
    fr = cfg.friction
    f0 = fr.reference_pressure * contact_areas(model, cd, cfg.contact.nodes) if fr.pressure_exponent != 1.0 else 1.0
    law = FrictionLaw(fr.mu_static, fr.mu_kinetic, fr.weakening_velocity, fr.pressure_exponent, f0, cfg.contact.frame)
    system = ExplicitSystem(
        element_operator(fe), jnp.asarray(m), jnp.asarray(minv), jnp.asarray(core), float(core_mass),
        float(cfg.loading.core_mass), float(alpha), float(beta), float(dt),
        jnp.asarray(cd[:, 0]), jnp.asarray(cd[:, 1]), jnp.asarray(locs[0, cd[:, 0]]), jnp.asarray(locs[1, cd[:, 1]]),
        float(geo.apex_y), make_surface(cfg.surface), scan_of(cfg), make_load(cfg.loading), law,
        float(dyn.blowup_factor), force, visco, layer)
    probes = apex_probes(model, dyn.probe_depth)
    sensor = base_sensor(model, dyn.base_sensor_x * width, dyn.base_sensor_width)
    fr = cfg.output.field_rate
    field_every = int(round(dyn.sample_rate / fr)) if fr > 0 else 0  # checked: an integer divisor
    return DynamicSetup(cfg, system, model, cd, dt, dt_stable, omega_max, alpha, beta, n_sub, n_samples,
                        base_y, width * fe.depth, probes, sensor, field_every, scaling, free, prony, fluid_b, kappa)


class AcousticCompactnessWarning(UserWarning):
    """The fluid layer is not acoustically compact over the sampled band: a lumped pressure is approximate."""


def fluid_layer(cfg: Config, fe, minv: np.ndarray, width: float, force: bool):
    """``(FluidLayer, b (ndof,), kappa)`` of ``cfg.core`` on the skin of ``fe``."""
    c = cfg.core
    dofs, w = fluid_core.volume_weights(fe)
    area = width * fe.depth
    volume = fluid_core.layer_volume(area, c.fluid_thickness)
    kappa = c.fluid_bulk_modulus / volume
    b = np.zeros(fe.ndof)
    b[dofs] = w
    bmb = float(np.sum(w * w * minv[dofs])) + (area * area / cfg.loading.core_mass if force else 0.0)
    kl = fluid_core.compactness(c.fluid_bulk_modulus, c.fluid_density, max(width, c.fluid_thickness),
                                0.5 * cfg.dynamic.sample_rate)
    if kl > 0.5:
        warnings.warn(f"the fluid layer spans k L = {kl:.2g} at the Nyquist frequency ({0.5 * cfg.dynamic.sample_rate:g} Hz): "
                      f"it is not acoustically compact there, so the lumped (uniform) pressure is approximate; raise "
                      f"core.fluid_bulk_modulus or lower dynamic.sample_rate", AcousticCompactnessWarning, stacklevel=3)
    layer = fluid_core.FluidLayer(jnp.asarray(dofs), jnp.asarray(w), jnp.asarray(b), jnp.asarray(minv * b), kappa, area,
                                  cfg.loading.core_mass if force else 0.0, bmb, volume)
    return layer, b, kappa


class Sampler(eqx.Module):
    """Per-sample outputs of a state (JAX-traceable): forces, pressure proxies, energies, probes, fields.

    Attributes
    ----------
    base_y : int (nb,) vertical base DOFs; ``area`` (m^2) base length x depth.
    base_sensor : int (np,) base DOFs of the base sensor's patch; ``base_sensor_area`` (m^2).
    probe_dofs, probe_W : stress probe tables (see :class:`ridgedyn.physics.sensors.StressProbes`).
    fields : bool
        Also return ``field_u``, ``field_v``.
    """

    base_y: jnp.ndarray
    base_sensor: jnp.ndarray
    base_sensor_area: jnp.ndarray
    area: jnp.ndarray
    probe_dofs: jnp.ndarray
    probe_W: jnp.ndarray
    fields: bool = eqx.field(static=True)

    def signals(self, sys: ExplicitSystem, st: State) -> dict:
        """The :data:`ridgedyn.solvers.sampling.SIGNALS` of ``st``: pressure, base-sensor pressure (Pa), normal and
        friction force (N), core position (m), probe stresses (n_probe,) (Pa)."""
        r = sys.reaction(st)
        u_eff = st.u  # the displacement whose elastic stress is the stress: g_inf u + sum h_i when viscoelastic
        if sys.visco is not None:
            u_eff = sys.visco.g_inf * st.u + jnp.sum(st.h, axis=0)
        sig = (self.probe_W * u_eff[self.probe_dofs][:, None, :]).sum(-1)
        pressure = sys.pressure(st) if sys.fluid is not None else jnp.sum(r[self.base_y]) / self.area
        core_position = st.uc if sys.fluid is not None else st.u[self.base_y[0]]
        return dict(pressure=pressure, base_sensor_pressure=jnp.sum(r[self.base_sensor]) / self.base_sensor_area,
                    normal_force=jnp.sum(st.fn), friction_force=jnp.sum(st.ft), core_position=core_position,
                    probe_sxx=sig[:, 0], probe_syy=sig[:, 1], probe_sxy=sig[:, 2])

    def integrand(self, sys: ExplicitSystem, st: State) -> dict:
        """What an interval mean integrates over the steps (:mod:`ridgedyn.solvers.sampling`): the signals
        themselves (gathers from vectors the step keeps, such as ``K u``)."""
        return self.signals(sys, st)

    def signals_of(self, sys: ExplicitSystem, st: State, integral: dict) -> dict:
        """The signals of an interval mean of :meth:`integrand`: that mean itself."""
        return integral

    def __call__(self, sys: ExplicitSystem, st: State) -> dict:
        t = st.n * sys.dt
        kin, strain, _ = sys.energy(st)
        x = sys.X0 + st.u[sys.cx]
        y = sys.Y0 + st.u[sys.cy]
        shift = sys.scan.position(t)
        ys = sys.level(t) - sys.surface.height(x - shift)
        out = dict(
            **self.signals(sys, st),
            contact_fn=st.fn, contact_ft=st.ft, contact_state=st.cstate.astype(jnp.int8),
            surface_position=shift, kinetic=kin, strain=strain,
            damping_dissipated=st.w_damp, friction_dissipated=st.w_fric, external_work=st.w_ext,
            body_work=st.w_contact, impact_dissipated=st.w_impact,
            penetration=jnp.maximum(jnp.max(y - ys), 0.0),
            stick_node_steps=st.n_stick, stick_onsets=st.n_onset)
        if sys.visco is not None:
            out.update(viscous_dissipated=st.visc_half, viscous_work=st.w_arm, viscous_stored=st.psi_half)
        if sys.fluid is not None:
            out.update(fluid_energy=sys.energy_parts(st)[3])
        if self.fields:
            out.update(field_u=st.u, field_v=st.v)
        return out


def make_sampler(setup: DynamicSetup, fields: bool) -> Sampler:
    """The :class:`Sampler` of ``setup``."""
    return Sampler(jnp.asarray(setup.base_y), jnp.asarray(setup.base_sensor.dofs), jnp.asarray(setup.base_sensor.area),
                   jnp.asarray(setup.core_area), jnp.asarray(setup.probes.dofs), jnp.asarray(setup.probes.W), fields)
