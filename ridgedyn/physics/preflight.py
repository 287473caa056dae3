"""One validation pass before any run: every check that needs more than a key's own type and range.

:class:`~ridgedyn.config.Config` checks each key (type, range, choices) and the cross-field rules
that are pure arithmetic on the configuration. What needs the geometry, the mesh size, a surface
file or the sample rate is checked here, for every stage a command will run, *before* any stage
runs, so bad input is refused in seconds with one line naming the key (:class:`ConfigError`,
exit status 2 on the command line) instead of failing after minutes of work:

every stage
    no key of a model variant that is not selected, among those the stage reads, differs from the preset's value
    (:mod:`ridgedyn.config.inert`: ``surface.wavelength`` with a random surface is refused, not ignored).
``mesh``
    the profile can be meshed at ``mesh.size`` (trapezoid summits); the DOF count estimated without
    meshing (:func:`ridgedyn.fem.mesh.estimate_dofs`) is at most ``mesh.max_dofs``.
``quasistatic``
    ``loading.indentation`` within small strain of the slab (:func:`check_strain`; also ``dynamic`` in
    displacement control), tip contact on a ridged profile, an elastic skin on a rigid core, rate-independent Coulomb
    friction, a finger radius wider than the half-section for the curved indentation rules.
``dynamic``
    surface contact for flat skin, the stress probes inside the slab, ``output.field_rate`` dividing
    ``dynamic.sample_rate``, the texture's highest line ``v / lambda`` below the samples' Nyquist frequency (and
    the modal cutoff), the scan's reversal times, the random surface's cut-offs, a readable
    measured profile (:func:`ridgedyn.physics.surfaces.from_file`) and its length against the scan
    travel, and, warned only, a measured profile's height content above the frequency limit
    (:func:`check_profile_frequency`). The time-step check needs the assembled mesh (its stable step) and is
    :func:`check_time_step`, called by :func:`ridgedyn.solvers.explicit.setup.build_setup` before
    anything is integrated.
``spectrum``
    the band of interest below the Nyquist frequency of the run's samples, the analysis start inside
    the run, the BioTac-like channel's band below half its rate.

:func:`preflight` runs the checks of the stages named; every command calls it for all the stages it
will run before the first one starts.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import Iterable

import numpy as np
import scipy.fft

from ridgedyn.config import Config, ConfigError, DynamicConfig
from ridgedyn.config.derived import CONVERGED_MODAL_DT as _CONVERGED_MODAL_DT
from ridgedyn.config.derived import modal_substeps
from ridgedyn.config.inert import check_inert
from ridgedyn.fem.geometry import RidgeGeometry
from ridgedyn.fem.mesh import BYTES_PER_DOF, check_mesh_size  # noqa: F401 (BYTES_PER_DOF re-exported)
from ridgedyn.physics.strain import (MAX_NOMINAL_STRAIN, WARN_NOMINAL_STRAIN, LargeStrainWarning,  # noqa: F401
                                     check_strain, slab_height)  # (re-exported: the pre-run strain check lives with the in-run one)

#: Stages a command may run, in the main job's order.
STAGES = ("mesh", "quasistatic", "dynamic", "spectrum")

#: A requested output sample period forcing the step more than this factor below the stable step is refused.
MAX_STEP_REDUCTION = 10.0
#: A dynamic run records at least this many samples: the duration is rounded to whole sample periods, so a sample
#: period longer than the duration ran a whole period (1 s of sliding asked for 50 ms at 1 Hz).
MIN_SAMPLES = 2
#: the modal cutoff (Hz) at which the cutoff-convergence study converged (docs/theory/modal.md): the schema's default;
#: a lower one warns (:class:`ModalCutoffWarning`)
CONVERGED_CUTOFF = DynamicConfig().modal_cutoff
#: the modal step (s) the dt-convergence study found converged (docs/theory/modal.md; the default step's bound,
#: :data:`ridgedyn.solvers.modal.setup.DEFAULT_DT`): a longer ``dynamic.modal_dt`` warns (:class:`ModalStepWarning`)
CONVERGED_MODAL_DT = _CONVERGED_MODAL_DT
#: with ``contact.frame = 'surface'``, ``mu |dz/dx|`` must stay below this: at 1 a node sliding up the steepest slope
#: wedges (the slip force ``Fn (g + mu) / (1 - mu g)`` has no finite value), and the corrector's fixed-point passes
#: contract by about ``mu |dz/dx|`` each (:func:`ridgedyn.physics.contact.correct_surface_frame`)
WEDGE_LIMIT = 0.5
#: the largest ``dynamic.sample_rate`` the schema allows (Hz)
MAX_SAMPLE_RATE = next(f.metadata["hi"] for f in dataclasses.fields(DynamicConfig) if f.name == "sample_rate")
#: The modal solver's output Nyquist frequency may be at most this many times its cutoff: its modes
#: resolve nothing above the cutoff, and a faster sampling only multiplies steps and output.
MODAL_MAX_OVERSAMPLING = 10.0


class ModalCutoffWarning(UserWarning):
    """``dynamic.modal_cutoff`` is below the cutoff the modal solver's convergence study needed."""


class ModalStepWarning(UserWarning):
    """``dynamic.modal_dt`` gives a step longer than the one the modal solver's dt study found converged."""


class ScanTurnWarning(UserWarning):
    """A ``reverse`` or ``vshape`` scan turns back only after the end of the run."""


class ProfileLengthWarning(UserWarning):
    """A measured profile is shorter than the stretch of surface the contact nodes pass over."""


class ProfileAliasingWarning(UserWarning):
    """A measured profile has height content at wavelengths the scan maps above the samples' Nyquist frequency
    (or the modal cutoff)."""


#: a measured profile with more than this fraction of its height variance above the frequency limit of
#: :func:`check_profile_frequency` is warned (:class:`ProfileAliasingWarning`)
PROFILE_ALIASED_VARIANCE = 0.01


@dataclass(frozen=True)
class PreflightReport:
    """What :func:`preflight` found.

    Attributes
    ----------
    stages : tuple of str
        The stages checked.
    dofs : float
        Estimated DOF count of the mesh (0 when no stage meshes).
    """

    stages: tuple
    dofs: float = 0.0

    @property
    def memory_bytes(self) -> float:
        """Estimated peak memory of meshing, assembly and a modes solve (bytes)."""
        return self.dofs * BYTES_PER_DOF


def check_mesh(cfg: Config) -> float:
    """Refuse a mesh that cannot be built or would exceed ``mesh.max_dofs``; return the estimated DOF count."""
    return check_mesh_size(RidgeGeometry.from_config(cfg.geometry), cfg.mesh)


def check_quasistatic(cfg: Config) -> None:
    """What the quasi-static cascade needs: a pressed skin, tip contact, ridge tips, rate-independent Coulomb friction."""
    if not cfg.loading.indentation > 0:
        # no tip is pressed, so none has a friction limit: every tip "slipped" every step and the step was reported
        # as a slip wavelength (0.8 um, two steps)
        raise ConfigError(f"loading.indentation must be in (0, {MAX_NOMINAL_STRAIN * slab_height(cfg):.6g}] m for the "
                          f"quasi-static cascade (a tip that is not pressed has no friction limit), "
                          f"got {cfg.loading.indentation!r}")
    check_strain(cfg)
    if cfg.contact.nodes != "tips":
        raise ConfigError(f"contact.nodes must be 'tips' for the quasi-static cascade, got {cfg.contact.nodes!r}")
    if cfg.geometry.ridge_profile not in ("triangle", "rounded"):
        raise ConfigError("geometry.ridge_profile must be 'triangle' or 'rounded' for the quasi-static cascade "
                          f"(it loads the ridge tips), got {cfg.geometry.ridge_profile!r}")
    if cfg.material.model != "elastic":
        raise ConfigError(f"material.model must be 'elastic' for the quasi-static cascade (a Prony skin is a "
                          f"dynamic model), got {cfg.material.model!r}")
    if cfg.core.model != "rigid":
        raise ConfigError(f"core.model must be 'rigid' for the quasi-static cascade (its base is fixed), "
                          f"got {cfg.core.model!r}")
    fr = cfg.friction
    if fr.weakening_velocity != 0.0:
        raise ConfigError("friction.weakening_velocity must be 0 for the quasi-static cascade (rate-independent "
                          f"Coulomb only), got {fr.weakening_velocity!r}")
    if fr.pressure_exponent != 1.0:
        raise ConfigError("friction.pressure_exponent must be 1 for the quasi-static cascade (rate-independent "
                          f"Coulomb only), got {fr.pressure_exponent!r}")
    ld = cfg.loading
    if ld.curvature != "flat":
        g = RidgeGeometry.from_config(cfg.geometry)
        reach = float(np.abs(g.apex_x - g.width / 2).max())
        if ld.curvature_radius <= reach:
            raise ConfigError(f"loading.curvature_radius must be in ({reach:.4g}, 10] (wider than the "
                              f"half-section) for the {ld.curvature!r} rule, got {ld.curvature_radius!r}")


def check_scan(cfg: Config) -> None:
    """Reversal times of the ``reverse`` and ``vshape`` scan profiles."""
    sc, t0, T = cfg.scan, cfg.loading.ramp_time, cfg.dynamic.duration
    if sc.profile == "reverse" and sc.reverse_time and sc.reverse_time < t0 + sc.ramp_time:
        raise ConfigError(f"scan.reverse_time must be 0 or in [{t0 + sc.ramp_time:g}, inf) (after the load and "
                          f"velocity ramps), got {sc.reverse_time!r}")
    if sc.profile == "vshape" and not sc.reverse_time and T <= t0:
        raise ConfigError(f"scan.reverse_time must be > 0 for profile 'vshape' when the load ramp fills the run, "
                          f"got {sc.reverse_time!r}")
    # a turn after the end of the run is allowed (the first part of a longer protocol), but said
    turn = sc.reverse_time if sc.profile == "reverse" else t0 + sc.reverse_time
    if sc.profile in ("reverse", "vshape") and sc.reverse_time and turn >= T:
        what = "reversal" if sc.profile == "reverse" else "first turn-back (loading.ramp_time + reverse_time)"
        warnings.warn(f"scan.profile = {sc.profile!r}: its {what} at {turn:g} s is after the end of the run "
                      f"(dynamic.duration = {T:g} s), so the scan never turns back; this run is the first part of "
                      f"the protocol only", ScanTurnWarning, stacklevel=3)


def check_surface(cfg: Config):
    """Build (and so validate) the surface of ``cfg.surface``; warn if a measured profile is too short.

    Returns
    -------
    Surface
    """
    from ridgedyn.physics.scan import scan_of
    from ridgedyn.physics.random_surface import check_band, table_points
    from ridgedyn.physics.surfaces import MAX_TABLE_POINTS, check_slope, make_surface

    s = cfg.surface
    if s.kind == "random":
        check_band(s.lambda_min, s.lambda_max, s.length)      # before the table's size is computed from them
        n = table_points(s.length, s.lambda_min, s.points_per_lambda_min)
        if n > MAX_TABLE_POINTS:
            raise ConfigError(f"surface.lambda_min must be at least "
                              f"{s.points_per_lambda_min * s.length / MAX_TABLE_POINTS:.3g} m "
                              f"for surface.length = {s.length:g} m and surface.points_per_lambda_min = "
                              f"{s.points_per_lambda_min} (the table would have {n:.3g} points), got {s.lambda_min!r}")
    if s.kind == "file" and not s.file:
        raise ConfigError("surface.file must name a CSV of x,z when surface.kind = 'file', got ''")
    surf = make_surface(s)
    slope = check_slope(s, surf, cfg.contact.frame)
    if cfg.contact.frame == "surface" and cfg.friction.mu_static * slope >= WEDGE_LIMIT:   # mu_kinetic <= mu_static
        raise ConfigError(f"friction.mu_static must be in (0, {WEDGE_LIMIT / slope:.4g}) with contact.frame = 'surface' on "
                          f"this surface (its steepest slope is {slope:.3g}; mu |dz/dx| must stay below {WEDGE_LIMIT:g}: at 1 a "
                          f"node sliding up it wedges, with no sliding solution), got {cfg.friction.mu_static!r}")
    if s.kind == "file":
        check_profile_frequency(cfg, surf)
        g = RidgeGeometry.from_config(cfg.geometry)
        t = np.linspace(0.0, cfg.dynamic.duration, 2001)
        pos = np.asarray(scan_of(cfg).position(t))
        need_lo, need_hi = 0.0 - float(pos.max()), g.width - float(pos.min())
        have_lo, have_hi = float(surf.x0), float(surf.x0) + float(surf.dx) * (surf.z.shape[0] - 1)
        if need_lo < have_lo - 1e-12 or need_hi > have_hi + 1e-12:
            warnings.warn(
                f"surface.file {s.file!r} covers x in [{have_lo:.6g}, {have_hi:.6g}] m, but the skin "
                f"(width {g.width:.4g} m) passes over [{need_lo:.6g}, {need_hi:.6g}] m during the scan; beyond the "
                f"ends the height is held at the end values (a flat continuation)", ProfileLengthWarning, stacklevel=3)
    return surf


def check_dynamic(cfg: Config) -> None:
    """Everything a dynamic run needs that can be checked before meshing."""
    g = cfg.geometry
    if g.ridge_profile == "flat" and cfg.contact.nodes == "tips":
        raise ConfigError("contact.nodes must be 'surface' for geometry.ridge_profile = 'flat' (smooth skin has no "
                          "tips), got 'tips'")
    if cfg.loading.mode == "displacement":
        check_strain(cfg)
    dyn = cfg.dynamic
    if not dyn.probe_depth < g.skin_thickness:
        raise ConfigError(f"dynamic.probe_depth must be in [0, {g.skin_thickness:g}) (inside the slab: "
                          f"geometry.skin_thickness), got {dyn.probe_depth!r}")
    if dyn.duration * dyn.sample_rate < MIN_SAMPLES * (1 - 1e-9):
        if MIN_SAMPLES / dyn.duration > MAX_SAMPLE_RATE:   # no sample rate would do: the duration is the fault
            raise ConfigError(f"dynamic.duration must be at least {MIN_SAMPLES / dyn.sample_rate:.6g} s ({MIN_SAMPLES} "
                              f"samples at dynamic.sample_rate = {dyn.sample_rate:g} Hz), got {dyn.duration!r}")
        raise ConfigError(f"dynamic.sample_rate must be at least {MIN_SAMPLES / dyn.duration:.6g} Hz ({MIN_SAMPLES} "
                          f"samples in dynamic.duration = {dyn.duration:g} s), got {dyn.sample_rate!r}")
    fr = cfg.output.field_rate
    if fr > 0:
        k = int(round(dyn.sample_rate / fr))
        if k < 1 or abs(k * fr - dyn.sample_rate) > 1e-9 * dyn.sample_rate:
            raise ConfigError(f"output.field_rate must divide dynamic.sample_rate={dyn.sample_rate:g} "
                              f"(sample_rate / k for an integer k >= 1), got {fr!r}")
    if dyn.solver == "modal":
        if dyn.driver != "scan":
            raise ConfigError(f"dynamic.driver must be 'scan' with dynamic.solver = 'modal' (the diffrax driver steps the "
                              f"explicit solver), got {dyn.driver!r}")
        if dyn.dt > 0:
            raise ConfigError(f"dynamic.dt must be 0 with dynamic.solver = 'modal' (it is the explicit solver's step; "
                              f"the modal step is dynamic.modal_dt), got {dyn.dt!r}")
        if dyn.mass_scaling_dt > 0:
            raise ConfigError(f"dynamic.mass_scaling_dt must be 0 with dynamic.solver = 'modal' (the modal step has no "
                              f"stability limit to raise), got {dyn.mass_scaling_dt!r}")
        Ts = 1.0 / dyn.sample_rate
        if dyn.modal_dt > Ts * (1 + 1e-12):
            raise ConfigError(f"dynamic.modal_dt must be in [0, {Ts:.6g}] (at most the output sample period "
                              f"1/dynamic.sample_rate), got {dyn.modal_dt!r}")
        if dyn.modal_cutoff < CONVERGED_CUTOFF * (1 - 1e-12):
            warnings.warn(f"dynamic.modal_cutoff = {dyn.modal_cutoff:g} Hz is below the {CONVERGED_CUTOFF:g} Hz at which "
                          f"the modal solver's cutoff study converged (at 10 kHz the default random surface's 60-500 Hz "
                          f"band power was 23.5 % low, its stick-slip events reaching above 10 kHz): double it to check "
                          f"a result", ModalCutoffWarning, stacklevel=3)
        step = Ts / modal_substeps(dyn.sample_rate, dyn.modal_dt) if dyn.modal_dt > 0 else 0.0   # as the set-up rounds it
        if step > CONVERGED_MODAL_DT * (1 + 1e-9):
            warnings.warn(f"dynamic.modal_dt = {dyn.modal_dt:g} s gives a step of {step:.4g} s, longer than the "
                          f"{CONVERGED_MODAL_DT:g} s at which the modal solver's dt study converged (on a stick-slip "
                          f"grating, 12.5 us halved the stick fraction, 0.048 against the explicit solver's 0.093, and "
                          f"50 us put the 60-500 Hz band power 25 % high): halve it to check a result, or 0 for the "
                          f"default", ModalStepWarning, stacklevel=3)
        top = 2 * MODAL_MAX_OVERSAMPLING * dyn.modal_cutoff
        if dyn.sample_rate > top * (1 + 1e-12):
            raise ConfigError(f"dynamic.sample_rate must be in (0, {top:g}] Hz with dynamic.solver = 'modal' (its "
                              f"Nyquist frequency at most {MODAL_MAX_OVERSAMPLING:g}x dynamic.modal_cutoff = "
                              f"{dyn.modal_cutoff:g} Hz, above which the modes resolve nothing), got {dyn.sample_rate!r}")
    if dyn.driver == "diffrax" and dyn.sampling != "instant":
        raise ConfigError(f"dynamic.sampling must be 'instant' with dynamic.driver = 'diffrax' (its SaveAt records the "
                          f"state at the sample times; the interval means are the scan driver's), got {dyn.sampling!r}")
    check_texture_frequency(cfg)
    check_scan(cfg)
    check_surface(cfg)


def texture_frequency(cfg: Config) -> tuple[float, str] | None:
    """The highest frequency (Hz) at which the scan drives the texture, ``|scan.velocity| / lambda``, and the key of
    its shortest wavelength ``lambda`` (``surface.wavelength`` of a sine, ``surface.lambda_min`` of a random
    surface); None for a flat or measured surface."""
    s, v = cfg.surface, abs(cfg.scan.velocity)
    if s.kind == "sine":
        return v / s.wavelength, "surface.wavelength"
    if s.kind == "random":
        return v / s.lambda_min, "surface.lambda_min"
    return None


def check_texture_frequency(cfg: Config) -> None:
    """The texture's highest line below the output samples' Nyquist frequency, and, for the modal solver, below
    its cutoff.

    A line above half the sample rate would be recorded at ``|k fs - f|``, a plausible line at the wrong frequency:
    in full by the instantaneous samples (``dynamic.sampling = "instant"``), and only attenuated by the interval
    means (:func:`ridgedyn.solvers.sampling.interval_mean_response`: 0.63 at 0.5 fs, 0.29 at 0.75 fs). Above the modal cutoff
    the skin would answer the texture with the residual flexibility's static response, not its dynamics.
    """
    tf = texture_frequency(cfg)
    if tf is None or tf[0] == 0.0:
        return
    f, key = tf
    dyn = cfg.dynamic
    lam = getattr(cfg.surface, key.split(".")[1])
    what = (f"the texture's line |scan.velocity| / {key} = {abs(cfg.scan.velocity):g} m/s / {lam:g} m = {f:.6g} Hz")
    if dyn.sample_rate < 2.0 * f * (1 - 1e-12):
        raise ConfigError(f"dynamic.sample_rate must be at least {2.0 * f:.6g} Hz (twice {what}: sampled slower, the "
                          f"record shows it aliased at {abs(f - dyn.sample_rate * round(f / dyn.sample_rate)):.6g} Hz), "
                          f"got {dyn.sample_rate!r}")
    if dyn.solver == "modal" and dyn.modal_cutoff < f:
        raise ConfigError(f"dynamic.modal_cutoff must be at least {f:.6g} Hz ({what}: above the cutoff the modes miss "
                          f"the skin's dynamic response to it), got {dyn.modal_cutoff!r}")


def variance_above(z, dx: float, k: float) -> float:
    """Fraction of the height variance of a profile ``z`` (n,) (m), sampled every ``dx`` (m), at spatial
    frequencies above ``k`` (1/m): one-sided periodogram of the mean-removed profile.

    The profile is zero-padded to the next length the FFT factors fast (:func:`scipy.fft.next_fast_len`; none
    when ``n`` already is one). A table of ten million points whose length had a large prime factor took 4.2 s
    to transform unpadded, most of a ``config check``'s 9 s; padded it takes a fraction of a second. The padding
    smooths the periodogram by the window of the profile's length, so the fraction moves only by the power within
    about one bin of ``k``.
    """
    z = np.asarray(z, float)
    n = scipy.fft.next_fast_len(z.size, real=True)
    Z = np.abs(scipy.fft.rfft(z - z.mean(), n=n)) ** 2
    Z[1:(n + 1) // 2] *= 2.0                 # one-sided: the bins that stand for two
    kk = scipy.fft.rfftfreq(n, dx)
    total = float(Z[1:].sum())
    return float(Z[kk > k].sum()) / total if total > 0 else 0.0


def check_profile_frequency(cfg: Config, surf) -> None:
    """Warn when more than :data:`PROFILE_ALIASED_VARIANCE` of a measured profile's height variance lies at spatial
    frequencies the scan maps above the output samples' Nyquist frequency (or, for the modal solver, its cutoff):
    that part of the texture would be recorded aliased (or answered only statically). A measured profile's fine
    content may be its instrument's noise, so this warns instead of refusing; :func:`check_texture_frequency` refuses
    the synthetic surfaces, whose content is set by their keys."""
    v, dyn = abs(cfg.scan.velocity), cfg.dynamic
    if v == 0.0:
        return
    limit, name = 0.5 * dyn.sample_rate, f"the samples' Nyquist frequency ({0.5 * dyn.sample_rate:g} Hz)"
    if dyn.solver == "modal" and dyn.modal_cutoff < limit:
        limit, name = dyn.modal_cutoff, f"dynamic.modal_cutoff ({dyn.modal_cutoff:g} Hz)"
    share = variance_above(surf.z, float(surf.dx), limit / v)
    if share > PROFILE_ALIASED_VARIANCE:
        warnings.warn(f"surface.file {cfg.surface.file!r}: {100 * share:.3g} % of the profile's height variance lies at "
                      f"wavelengths below |scan.velocity| / {limit:g} Hz = {v / limit:.3g} m, which the scan maps above "
                      f"{name}: that part of the texture is recorded aliased (or, above the cutoff, answered statically); "
                      f"raise dynamic.sample_rate (and dynamic.modal_cutoff) or low-pass the profile",
                      ProfileAliasingWarning, stacklevel=3)


def check_time_step(cfg: Config, dt_stable: float) -> None:
    """Refuse a user step above the stable one, and an output sample period that forces the step far below it.

    The step divides the sample period ``1 / dynamic.sample_rate``; a period shorter than
    ``dt_stable / MAX_STEP_REDUCTION`` makes it the step, and the run that many times slower than it
    needs to be.

    Parameters
    ----------
    cfg : Config
    dt_stable : float
        Stable step (s) of the assembled system, damping included.
    """
    if cfg.dynamic.dt > dt_stable:
        raise ConfigError(f"dynamic.dt must be in [0, {dt_stable:.4g}] (the stable limit of this mesh, material and "
                          f"damping), got {cfg.dynamic.dt!r}")
    T = 1.0 / cfg.dynamic.sample_rate
    if T * MAX_STEP_REDUCTION < dt_stable:
        raise ConfigError(
            f"dynamic.sample_rate must be in (0, {MAX_STEP_REDUCTION / dt_stable:.4g}] Hz for this mesh: "
            f"{cfg.dynamic.sample_rate:g} Hz forces the step to dt = {T:.4g} s, more than "
            f"{MAX_STEP_REDUCTION:g}x below the stable step {dt_stable:.4g} s")


def check_spectrum(cfg: Config) -> None:
    """The spectrum of a dynamic run of ``cfg``: band below Nyquist, start inside the run, sensor band."""
    sp, dyn = cfg.spectrum, cfg.dynamic
    nyq = dyn.sample_rate / 2
    if sp.band_high > nyq * (1 + 1e-12):
        raise ConfigError(f"spectrum.band_high must be in ({sp.band_low:g}, {nyq:g}] Hz (the Nyquist frequency of "
                          f"dynamic.sample_rate = {dyn.sample_rate:g} Hz), got {sp.band_high!r}")
    if sp.start_time >= dyn.duration:
        raise ConfigError(f"spectrum.start_time must be in [0, {dyn.duration:g}) s (inside dynamic.duration), "
                          f"got {sp.start_time!r}")
    if sp.sensor == "biotac":
        if not sp.sensor_band_low < sp.sensor_band_high:
            raise ConfigError(f"spectrum.sensor_band_low must be in (0, spectrum.sensor_band_high="
                              f"{sp.sensor_band_high:g}), got {sp.sensor_band_low!r}")
        if not sp.sensor_band_high < sp.sensor_rate / 2:
            raise ConfigError(f"spectrum.sensor_band_high must be in (0, {sp.sensor_rate / 2:g}) (half of "
                              f"spectrum.sensor_rate), got {sp.sensor_band_high!r}")


_CHECKS = {"quasistatic": check_quasistatic, "dynamic": check_dynamic, "spectrum": check_spectrum}


def preflight(cfg: Config, stages: Iterable[str], inert: bool = True) -> PreflightReport:
    """Run every check of the named ``stages`` (see :data:`STAGES`); raise :class:`ConfigError` on the first failure.

    Every stage meshes except ``spectrum``; the mesh is checked first (it is the cheapest refusal of
    the most expensive mistake), after the keys the configuration switches off in those stages
    (:func:`ridgedyn.config.inert.check_inert`; ``inert=False`` leaves that to the caller, as the main job
    does for its stages on two configurations, :func:`ridgedyn.config.inert.check_job`).
    """
    stages = tuple(stages)
    unknown = [s for s in stages if s not in STAGES]
    if unknown:
        raise ValueError(f"unknown stage(s) {unknown}; stages are {STAGES}")
    if inert:
        check_inert(cfg, stages)
    dofs = check_mesh(cfg) if any(s != "spectrum" for s in stages) else 0.0
    for s in stages:
        if s in _CHECKS:
            _CHECKS[s](cfg)
    return PreflightReport(stages, dofs)
