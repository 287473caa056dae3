"""Configuration schema: the one source of defaults, and the validation of every key.

Every key lives in a frozen dataclass per section; its metadata carries the
unit, the allowed range and a one-line description. The documentation's configuration
reference is generated from the same metadata (:func:`reference_table`), so
documentation cannot drift from the code. Reading files, ``--set`` overrides and presets
into a :class:`Config` is :mod:`ridgedyn.config.loading`.

All values are SI (metres, pascals, seconds, kilograms, hertz).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

INCH = 0.0254  # m


from ridgedyn.errors import ConfigError, DeprecatedKeyWarning  # noqa: E402  (ConfigError re-exported by ridgedyn.config)

#: Deprecated keys and the keys that replaced them. A deprecated key is accepted in TOML files,
#: ``--set`` and :meth:`Config.replace`, mapped to its replacement, and warned about
#: (:class:`~ridgedyn.errors.DeprecatedKeyWarning`); giving both names is an error.
DEPRECATED_KEYS: dict[str, str] = {
    "geometry.ridge_width": "geometry.ridge_period",
    "dynamic.sensor_x": "dynamic.base_sensor_x",
    "dynamic.sensor_width": "dynamic.base_sensor_width",
}


def _warn_deprecated(old: str, stacklevel: int = 2) -> None:
    import warnings

    warnings.warn(f"{old} is deprecated: use {DEPRECATED_KEYS[old]} (same meaning)", DeprecatedKeyWarning,
                  stacklevel=stacklevel)


def _p(default, unit: str, doc: str, *, lo=None, hi=None, lo_open=False, hi_open=False,
       choices=None, kind=None):
    """Declare one configuration key (dataclass field with validation metadata)."""
    kind = kind or type(default)
    return field(default=default, metadata=dict(
        unit=unit, doc=doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
        choices=choices, kind=kind))


def _range_text(m) -> str:
    if m["choices"] is not None:
        return "one of " + ", ".join(repr(c) for c in m["choices"])
    lo = "-inf" if m["lo"] is None else f"{m['lo']:g}"
    hi = "inf" if m["hi"] is None else f"{m['hi']:g}"
    left = "(" if (m["lo"] is None or m["lo_open"]) else "["
    right = ")" if (m["hi"] is None or m["hi_open"]) else "]"
    return f"in {left}{lo}, {hi}{right}"


def _check_value(name: str, value: Any, m) -> Any:
    """Coerce and validate one value; raise ConfigError naming ``name``."""
    kind = m["kind"]
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name} must be a boolean (true/false), got {value!r}")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name} must be a string, got {value!r}")
        if m["choices"] is not None and value not in m["choices"]:
            raise ConfigError(f"{name} must be {_range_text(m)}, got {value!r}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and math.isfinite(value) and value.is_integer():
                value = int(value)
            else:
                raise ConfigError(f"{name} must be an integer {_range_text(m)}, got {value!r}")
    elif kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{name} must be a number {_range_text(m)}, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{name} must be a finite number {_range_text(m)}, got {value!r}")
    lo, hi = m["lo"], m["hi"]
    bad = (lo is not None and (value < lo or (m["lo_open"] and value == lo))) or \
          (hi is not None and (value > hi or (m["hi_open"] and value == hi)))
    if bad:
        raise ConfigError(f"{name} must be {_range_text(m)}, got {value!r}")
    return value


class _Section:
    """Mixin: validate every field on construction."""

    _name = ""

    def __post_init__(self):
        for f in fields(self):
            v = _check_value(f"{self._name}.{f.name}", getattr(self, f.name), f.metadata)
            object.__setattr__(self, f.name, v)

    @classmethod
    def check(cls, key: str, value: Any) -> Any:
        """Validate one ``value`` of this section's ``key`` against its declared type and range, as construction
        does; return it coerced, or raise ConfigError naming ``section.key``. For library functions that take a
        key's value as an argument, so that the range is declared once, in the schema."""
        return _check_value(f"{cls._name}.{key}", value, cls.__dataclass_fields__[key].metadata)


@dataclass(frozen=True)
class GeometryConfig(_Section):
    _name = "geometry"
    n_ridges: int = _p(20, "-", "number of ridges across the section", lo=1, hi=400)
    ridge_period: float = _p(INCH / 64, "m", "ridge period (centre-to-centre spacing; the thesis's print width pwd, 1/64 in); "
                             "deprecated alias: geometry.ridge_width", lo=0, lo_open=True, hi=0.01)
    ridge_height: float = _p(INCH / 128, "m", "ridge height pht (thesis 1/128 in)", lo=0, lo_open=True, hi=0.01)
    skin_thickness: float = _p(INCH / 16, "m", "slab thickness sth below the ridges (thesis 1/16 in)", lo=0, lo_open=True, hi=0.1)
    ridge_profile: str = _p("triangle", "-", "ridge shape: triangle (thesis), rounded (filleted apex), trapezoid "
                            "(flat summit of top_width), flat (smooth skin)", choices=("triangle", "rounded", "trapezoid", "flat"))
    tip_radius: float = _p(40e-6, "m", "apex fillet radius of the rounded profile", lo=0, lo_open=True, hi=0.01)
    top_width: float = _p(INCH / 128, "m", "width of the flat summit of the trapezoid profile (< ridge_period)",
                          lo=0, lo_open=True, hi=0.01)

    @property
    def ridge_width(self) -> float:
        """Deprecated name of :attr:`ridge_period` (warns)."""
        _warn_deprecated("geometry.ridge_width", stacklevel=3)
        return self.ridge_period


@dataclass(frozen=True)
class MeshConfig(_Section):
    _name = "mesh"
    size: float = _p(INCH / 256, "m", "target element size in the slab (uniform refinement of the ridge_period/2 grid until below it)",
                     lo=0, lo_open=True, hi=0.01)
    tip_refinement: int = _p(2, "-", "passes of local refinement around each ridge apex (trapezoid: each summit edge)", lo=0, hi=10)
    tip_refinement_radius: float = _p(100e-6, "m", "radius of the first local refinement pass (halved each pass)",
                                      lo=0, lo_open=True, hi=0.01)
    max_dofs: int = _p(2_000_000, "-", "refuse meshes whose estimated DOF count exceeds this (meshing, assembly and the "
                       "modes solve took 5.3 kB per DOF at 2e5 DOFs: 2e6 DOFs is about 11 GB, under half of a 24 GB "
                       "machine); raise it on a larger machine", lo=1, hi=10**12)
    contact_spacing: float = _p(0.0, "m", "largest distance between neighbouring P2 nodes on the contact band of the top "
                                "surface (0 = off); >= 8 spacings per shortest surface wavelength for mesh-converged "
                                "spectra (6.25 um for 50 um textures)", lo=0, hi=0.01)
    contact_band: float = _p(0.0, "m", "half-width, either side of each apex axis, of the band refined to contact_spacing "
                             "(0 = the whole top surface); must cover the contact patches (ridgedyn.physics.indentation)",
                             lo=0, hi=0.01)


@dataclass(frozen=True)
class MaterialConfig(_Section):
    _name = "material"
    youngs_modulus: float = _p(8.0e4, "Pa", "Young's modulus E (thesis preset: calibrated to its Fig. 11)", lo=0, lo_open=True, hi=1e12)
    poissons_ratio: float = _p(0.4, "-", "Poisson's ratio nu (TouchSim skin value)", lo=-1, hi=0.5, lo_open=True, hi_open=True)
    density: float = _p(1100.0, "kg/m^3", "mass density rho (soft silicone / skin)", lo=0, lo_open=True, hi=1e5)
    depth: float = _p(1.0, "m", "out-of-plane thickness (COMSOL's 2D default, 1 m); forces scale with it", lo=0, lo_open=True, hi=10)
    plane: str = _p("strain", "-", "2D idealisation", choices=("strain", "stress"))
    model: str = _p("elastic", "-", "skin law: elastic, or prony (generalized Maxwell; youngs_modulus is then the "
                    "instantaneous modulus, g_inf = 1 - g1 - g2 - g3 the relaxed fraction; ridgedyn.physics.viscoelastic)",
                    choices=("elastic", "prony"))
    prony_g1: float = _p(0.665, "-", "Prony term 1 magnitude (fraction of the instantaneous modulus; fit of the 80 % "
                         "hysteretic loss of Wang & Hayward 2007 at the Pawluk & Howe 1999 time constants)", lo=0, hi=1, hi_open=True)
    prony_tau1: float = _p(4e-3, "s", "Prony term 1 time constant (Pawluk & Howe 1999: ~4 ms)", lo=0, lo_open=True, hi=1e4)
    prony_g2: float = _p(0.192, "-", "Prony term 2 magnitude (as prony_g1; 0 drops the term)", lo=0, hi=1, hi_open=True)
    prony_tau2: float = _p(70e-3, "s", "Prony term 2 time constant (Pawluk & Howe 1999: ~70 ms)", lo=0, lo_open=True, hi=1e4)
    prony_g3: float = _p(0.109, "-", "Prony term 3 magnitude (as prony_g1; 0 drops the term)", lo=0, hi=1, hi_open=True)
    prony_tau3: float = _p(1.4, "s", "Prony term 3 time constant (Pawluk & Howe 1999: ~1.4 s)", lo=0, lo_open=True, hi=1e4)


@dataclass(frozen=True)
class CoreConfig(_Section):
    _name = "core"
    model: str = _p("rigid", "-", "what carries the skin's inner face: rigid (fixed base, or the rigid core in force mode) or "
                    "fluid (a lumped compressible fluid layer over a rigid core, sealed at the section's ends; "
                    "ridgedyn.physics.fluid_core)", choices=("rigid", "fluid"))
    fluid_bulk_modulus: float = _p(2.2e9, "Pa", "bulk modulus K_f of the fluid (water: 2.2 GPa)", lo=0, lo_open=True, hi=1e12)
    fluid_thickness: float = _p(2e-3, "m", "thickness t_f of the fluid layer between skin and core (V = width x depth x t_f)",
                                lo=0, lo_open=True, hi=1.0)
    fluid_density: float = _p(1000.0, "kg/m^3", "fluid density (only for the acoustic-compactness check of the lumped model)",
                              lo=0, lo_open=True, hi=1e5)


@dataclass(frozen=True)
class ContactConfig(_Section):
    _name = "contact"
    nodes: str = _p("tips", "-", "contact nodes: tips (ridge apexes) or surface (every top node; needed for flat skin)",
                    choices=("tips", "surface"))
    patch_halfwidth: float = _p(0.0, "m", "half-width of the rigid tie patch around each apex (0: apex node only)", lo=0, hi=0.01)
    frame: str = _p("small_slope", "-", "frame of Coulomb's law at a node (dynamics): small_slope (normal -y, tangent x; leaves "
                    "out the normal force's share z' Fn along x) or surface (the surface's own tangent and normal)", choices=("small_slope", "surface"))


@dataclass(frozen=True)
class FrictionConfig(_Section):
    _name = "friction"
    mu_static: float = _p(0.2, "-", "static friction coefficient (thesis 'SlipRatio')", lo=0, lo_open=True, hi=10)
    mu_kinetic: float = _p(0.2, "-", "kinetic friction coefficient (<= mu_static)", lo=0, hi=10)
    law: str = _p("thesis", "-", "quasi-static slip law: thesis (tangential load off) or coulomb (mu_kinetic*Fn opposing slip)",
                  choices=("thesis", "coulomb"))
    weakening_velocity: float = _p(0.0, "m/s", "v_c of mu(v)=mu_k+(mu_s-mu_k)exp(-|v|/v_c); 0 = off", lo=0, hi=100)
    pressure_exponent: float = _p(1.0, "-", "m in friction ~ Fn^m (1 = Coulomb; <1 sub-linear, Wandersman 2011)", lo=0, lo_open=True, hi=1)
    reference_pressure: float = _p(100.0, "Pa", "p0 of the sub-linear law: local friction stress = mu*p0*(p/p0)^m, p = node force / "
                                   "tributary area (dynamics)", lo=0, lo_open=True, hi=1e9)


@dataclass(frozen=True)
class LoadingConfig(_Section):
    _name = "loading"
    indentation: float = _p(2e-6, "m", "downward displacement of the middle tip(s)", lo=0, hi=1e-3)
    curvature: str = _p("flat", "-", "indentation over the tips: flat, thesis (appendix sqrt rule), geometric (rigid circle)",
                        choices=("flat", "thesis", "geometric"))
    curvature_radius: float = _p(5e-3, "m", "finger radius of curvature (thesis text: 0.5 cm)", lo=0, lo_open=True, hi=10)
    mode: str = _p("displacement", "-", "dynamic normal loading: displacement (base fixed) or force (rigid core rides)",
                   choices=("displacement", "force"))
    normal_force: float = _p(0.6, "N", "prescribed total normal force in force mode", lo=0, lo_open=True, hi=1e4)
    ramp_time: float = _p(5e-3, "s", "duration of the indentation / force ramp", lo=0, hi=100)
    core_mass: float = _p(1e-3, "kg", "mass of the rigid core in force mode", lo=0, lo_open=True, hi=100)


@dataclass(frozen=True)
class SurfaceConfig(_Section):
    _name = "surface"
    kind: str = _p("flat", "-", "surface under the skin: flat, sine, random, file", choices=("flat", "sine", "random", "file"))
    amplitude: float = _p(1e-6, "m", "sine amplitude", lo=0, hi=1e-2)
    wavelength: float = _p(1e-3, "m", "sine wavelength", lo=0, lo_open=True, hi=1)
    rms: float = _p(0.5e-6, "m", "random surface rms height", lo=0, hi=1e-2)
    hurst: float = _p(0.8, "-", "Hurst exponent of the self-affine random surface", lo=0, lo_open=True, hi=1)
    lambda_min: float = _p(0.4e-3, "m", "short cutoff wavelength of the random surface (>= 8 contact-node spacings for "
                                        "mesh-converged spectra: 0.4 mm on the default mesh)", lo=0, lo_open=True, hi=1)
    lambda_max: float = _p(2e-3, "m", "long cutoff wavelength of the random surface", lo=0, lo_open=True, hi=10)
    length: float = _p(0.02, "m", "length of the generated random profile", lo=0, lo_open=True, hi=100)
    seed: int = _p(0, "-", "random seed (reproducible surfaces)", lo=0, hi=2**32 - 1)
    points_per_lambda_min: int = _p(32, "-", "table points per lambda_min of the random surface, rounded up to a power "
                                    "of two over the length (the C1 table's slope error at lambda_min is "
                                    "(2 pi / N)^2 / 6: 0.64 % at 32)", lo=4, hi=1024)
    file: str = _p("", "-", "CSV of x,z (m) for kind = file: x increasing, heights in metres")
    fill: str = _p("none", "-", "missing (NaN/empty) heights of the file: none (refused, naming the line) or interpolate "
                   "(linear from the neighbours, with a warning giving the count)", choices=("none", "interpolate"))


@dataclass(frozen=True)
class ScanConfig(_Section):
    _name = "scan"
    velocity: float = _p(0.02, "m/s", "scan speed (Vega-Bermudez 1991: 20 mm/s)", lo=0, hi=10)
    profile: str = _p("constant", "-", "constant (ramped start), reverse (sign flip at reverse_time), vshape (to-and-fro)",
                      choices=("constant", "reverse", "vshape"))
    ramp_time: float = _p(2e-3, "s", "velocity ramp at the start", lo=0, hi=100)
    reverse_time: float = _p(0.0, "s", "time of reversal (reverse) or half period (vshape); 0 = half the duration", lo=0, hi=1e4)


@dataclass(frozen=True)
class QuasistaticConfig(_Section):
    _name = "quasistatic"
    iterations: int = _p(200, "-", "number of iterations (thesis numsteps)", lo=2, hi=10_000_000)
    step: float = _p(0.4e-6, "m", "surface advance per iteration (thesis 80 um / 200)", lo=0, lo_open=True, hi=1e-3)
    reverse_at_iteration: int = _p(0, "-", "iteration after which the surface moves backwards (0 = never)", lo=0)
    backend: str = _p("condensed", "-", "condensed (Schur complement on the tips) or full (sparse re-solve)",
                      choices=("condensed", "full"))
    method: str = _p("stepping", "-", "stepping (thesis) or event (exact event-driven)", choices=("stepping", "event"))
    tip_load: str = _p("spring", "-", "tip loading: spring (kstiff, thesis) or constraint (exact)", choices=("spring", "constraint"))
    spring_stiffness: float = _p(1e10, "N/m", "thesis kstiff; warns (SoftSpringWarning) within 100x of the tips' own stiffness", lo=0, lo_open=True, hi=1e20)


@dataclass(frozen=True)
class DynamicConfig(_Section):
    _name = "dynamic"
    duration: float = _p(0.05, "s", "simulated time", lo=0, lo_open=True, hi=1e3)
    sample_rate: float = _p(20000.0, "Hz", "output / sensor sample rate", lo=0, lo_open=True, hi=1e9)
    sampling: str = _p("mean", "-", "how the signals (pressure, base_sensor_pressure, normal_force, friction_force, "
                       "core_position, probes) are recorded: mean (over each sample interval's steps, an anti-aliasing "
                       "filter; see ridgedyn.solvers.sampling) or instant (the value at the sample time, which folds "
                       "content above sample_rate / 2 back below it)", choices=("mean", "instant"))
    dt: float = _p(0.0, "s", "time step (0 = safety * stable limit)", lo=0, hi=1)
    safety: float = _p(0.9, "-", "fraction of the stable time step used", lo=0, lo_open=True, hi=1)
    damping_ratio: float = _p(0.05, "-", "Rayleigh damping ratio at damping_f1 and damping_f2", lo=0, hi=10)
    damping_f1: float = _p(100.0, "Hz", "first Rayleigh anchor frequency", lo=0, lo_open=True, hi=1e9)
    damping_f2: float = _p(20000.0, "Hz", "second Rayleigh anchor frequency (high: stiffness damping shrinks the explicit dt)",
                           lo=0, lo_open=True, hi=1e9)
    mass_scaling_dt: float = _p(0.0, "s", "selective mass scaling: target undamped stable step; only the elements that "
                                "limit it get density (0 = off; see ridgedyn.solvers.explicit.mass_scaling)", lo=0, hi=1e-3)
    driver: str = _p("scan", "-", "time loop: scan (jax.lax.scan, chunked) or diffrax (diffeqsolve, custom solver)",
                     choices=("scan", "diffrax"))
    chunk_samples: int = _p(200, "-", "samples per jitted chunk (checkpoint / interrupt granularity)", lo=1, hi=10_000_000)
    probe_depth: float = _p(0.2e-3, "m", "depth below the ridge roots of the stress probes (one under each apex)",
                            lo=0, hi=0.1)
    base_sensor_x: float = _p(0.5, "-", "centre of the base sensor (normal traction averaged over a patch of the fixed "
                              "base; variable base_sensor_pressure), fraction of the section width; deprecated alias: "
                              "dynamic.sensor_x", lo=0, hi=1)
    base_sensor_width: float = _p(1e-3, "m", "width of the base sensor's patch; deprecated alias: dynamic.sensor_width",
                                  lo=0, lo_open=True, hi=1)
    blowup_factor: float = _p(100.0, "-", "stop when kinetic energy exceeds this times the energy put in", lo=1, hi=1e12)
    solver: str = _p("modal", "-", "dynamic solver: modal (modes below modal_cutoff + residual flexibility, exact modal "
                     "step, contact solved on the contact DOFs; see docs/theory/modal.md) or explicit (central difference "
                     "on the full mesh, the reference)", choices=("explicit", "modal"))
    modal_cutoff: float = _p(20000.0, "Hz", "modal solver: keep every mode up to this frequency (the rest enters as "
                             "residual static flexibility; 20 kHz from the cutoff-convergence study)", lo=0, lo_open=True,
                             hi=1e7)
    modal_dt: float = _p(0.0, "s", "modal solver: time step, at most the sample period (0 = at most 6.25 us, the "
                         "dt-convergence study's step, and at most 1/8 of the sample period; rounded down to divide it)", lo=0, hi=1)
    modal_reach: float = _p(50e-6, "m", "modal solver: contact nodes within this height of the apex level enter the "
                            "contact solve (the others are checked to stay clear; 0 = every contact node)", lo=0, hi=1)
    modal_tol: float = _p(1e-10, "-", "modal solver: contact residual tolerance, relative to the total normal force",
                          lo=0, lo_open=True, hi=1e-2)
    modal_max_iter: int = _p(30, "-", "modal solver: Newton iterations per step at most", lo=1, hi=1000)
    modal_inverse: str = _p("single", "-", "modal solver: precision of the contact Jacobian's carried inverse, which only "
                            "preconditions the Newton step (residual, convergence test and answer stay in double; single "
                            "halves its memory traffic: 15-40 % less time a step at 30-860 candidates)",
                            choices=("single", "double"))
    modal_contact_slots: float = _p(1.0, "-", "modal solver: the candidates the contact solve holds at once, as a fraction "
                                    "of them (its cost goes as the square); when more nodes touch at once than it "
                                    "holds, the run repeats that chunk on 1.25x as many (1 = every candidate)", lo=0, lo_open=True, hi=1)
    modal_cache: bool = _p(True, "-", "modal solver: cache modes and residual flexibility on disk ($RIDGEDYN_CACHE_DIR "
                           "or ~/.cache/ridgedyn)")


@dataclass(frozen=True)
class SpectrumConfig(_Section):
    _name = "spectrum"
    band_low: float = _p(60.0, "Hz", "lower edge of the band of interest (Pacinian)", lo=0, hi=1e9)
    band_high: float = _p(500.0, "Hz", "upper edge of the band of interest (Pacinian)", lo=0, lo_open=True, hi=1e9)
    segment_duration: float = _p(0.0, "s", "Welch segment length (0 = auto: ~8 segments, but at least 4/band_low, at most the record)", lo=0, hi=1e4)
    overlap: float = _p(0.5, "-", "Welch segment overlap fraction", lo=0, hi=1, hi_open=True)
    window: str = _p("hann", "-", "Welch window", choices=("hann", "hamming", "blackman", "boxcar"))
    sensor: str = _p("none", "-", "sensor model applied before the spectrum", choices=("none", "biotac"))
    threads: int = _p(1, "-", "pyfftw threads", lo=1, hi=256)
    engine: str = _p("pyfftw", "-", "FFT engine (pyfftw falls back to scipy with a warning if it cannot load)", choices=("pyfftw", "scipy"))
    start_time: float = _p(0.0, "s", "analyse the signal from this time on (skip loading / scan ramps)", lo=0, hi=1e6)
    sensor_rate: float = _p(2200.0, "Hz", "BioTac-like channel sample rate (PAC ~2.2 kHz, Fishel & Loeb 2012)", lo=0, lo_open=True, hi=1e7)
    sensor_band_low: float = _p(10.0, "Hz", "BioTac-like band-pass lower -3 dB edge (~10 Hz, unverified)", lo=0, lo_open=True, hi=1e7)
    sensor_band_high: float = _p(1000.0, "Hz", "BioTac-like band-pass upper -3 dB edge (quoted ~1040 Hz, unverified; < sensor_rate/2)", lo=0, lo_open=True, hi=1e7)
    sensor_order: int = _p(2, "-", "Butterworth order of each band-pass edge", lo=1, hi=8)


@dataclass(frozen=True)
class OutputConfig(_Section):
    _name = "output"
    field_rate: float = _p(0.0, "Hz", "rate of full-field snapshots in dynamic runs (0 = none)", lo=0, hi=1e9)
    checkpoint_interval: float = _p(60.0, "s", "wall-clock interval between checkpoints of dynamic runs", lo=0, lo_open=True, hi=1e6)
    figures: bool = _p(True, "-", "write figures")


SECTIONS = {
    "geometry": GeometryConfig, "mesh": MeshConfig, "material": MaterialConfig, "core": CoreConfig,
    "contact": ContactConfig, "friction": FrictionConfig, "loading": LoadingConfig,
    "surface": SurfaceConfig, "scan": ScanConfig, "quasistatic": QuasistaticConfig,
    "dynamic": DynamicConfig, "spectrum": SpectrumConfig, "output": OutputConfig,
}


@dataclass(frozen=True)
class Config:
    """The full, validated configuration (one frozen dataclass per section)."""

    geometry: GeometryConfig = field(default_factory=GeometryConfig)
    mesh: MeshConfig = field(default_factory=MeshConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    core: CoreConfig = field(default_factory=CoreConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    friction: FrictionConfig = field(default_factory=FrictionConfig)
    loading: LoadingConfig = field(default_factory=LoadingConfig)
    surface: SurfaceConfig = field(default_factory=SurfaceConfig)
    scan: ScanConfig = field(default_factory=ScanConfig)
    quasistatic: QuasistaticConfig = field(default_factory=QuasistaticConfig)
    dynamic: DynamicConfig = field(default_factory=DynamicConfig)
    spectrum: SpectrumConfig = field(default_factory=SpectrumConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    #: Name of the preset the values were resolved from ("" = none: the built-in defaults). A record
    #: only (provenance): it is not part of the values, the hash or equality.
    preset: str = field(default="", compare=False)

    def __post_init__(self):
        if not isinstance(self.preset, str):
            raise ConfigError(f"preset must be a string, got {self.preset!r}")
        _cross_checks(self)

    def to_dict(self) -> dict:
        """Nested plain dict ``{section: {key: value}}`` (TOML/JSON-ready)."""
        return {s: dataclasses.asdict(getattr(self, s)) for s in SECTIONS}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    def to_toml(self) -> str:
        """The resolved configuration as TOML text (loads back to an equal Config, with its ``preset`` recorded)."""
        import tomli_w

        head = f"preset = {json.dumps(self.preset)}\n\n" if self.preset else ""
        return head + tomli_w.dumps(self.to_dict())

    def hash(self) -> str:
        """Stable SHA-256 prefix of the resolved configuration."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()[:16]

    def replace(self, **overrides: Any) -> "Config":
        """Return a copy with dotted-key overrides, e.g. ``replace(**{"friction.mu_static": 0.3})``."""
        from ridgedyn.config.loading import from_dict

        return dataclasses.replace(from_dict(self.to_dict(), overrides), preset=self.preset)


def _cross_checks(c: Config) -> None:
    if c.friction.mu_kinetic > c.friction.mu_static:
        raise ConfigError(f"friction.mu_kinetic must be in [0, friction.mu_static={c.friction.mu_static:g}], "
                          f"got {c.friction.mu_kinetic!r}")
    m = c.material
    gsum = m.prony_g1 + m.prony_g2 + m.prony_g3
    if m.model == "prony" and not (0 < gsum < 1):
        raise ConfigError(f"material.prony_g1 must be in [0, {max(0.0, 1 - m.prony_g2 - m.prony_g3):.6g}) so that "
                          f"g_inf = 1 - prony_g1 - prony_g2 - prony_g3 is in (0, 1) with at least one term, got "
                          f"{m.prony_g1!r} (g2 = {m.prony_g2!r}, g3 = {m.prony_g3!r})")
    it = c.quasistatic.iterations
    r = c.quasistatic.reverse_at_iteration
    if r != 0 and not (2 <= r < it):
        raise ConfigError(f"quasistatic.reverse_at_iteration must be 0 or in [2, {it - 1}], got {r!r}")
    if c.geometry.ridge_profile == "rounded":
        from ridgedyn.config.derived import fillet_drop
        g = c.geometry
        drop = fillet_drop(g.ridge_period, g.ridge_height, g.tip_radius)[1]
        if drop >= 0.9 * g.ridge_height:
            limit = g.tip_radius * 0.9 * g.ridge_height / drop
            raise ConfigError(f"geometry.tip_radius must be in (0, {limit:.3g}) for the fillet to fit the ridge, "
                              f"got {g.tip_radius!r}")
    if c.geometry.ridge_profile == "trapezoid" and c.geometry.top_width >= c.geometry.ridge_period:
        raise ConfigError(f"geometry.top_width must be in (0, geometry.ridge_period={c.geometry.ridge_period:g}) for the "
                          f"trapezoid profile, got {c.geometry.top_width!r}")
    if c.spectrum.band_low >= c.spectrum.band_high:
        raise ConfigError(f"spectrum.band_low must be in [0, spectrum.band_high={c.spectrum.band_high:g}), "
                          f"got {c.spectrum.band_low!r}")
    if c.dynamic.damping_f1 >= c.dynamic.damping_f2:
        raise ConfigError(f"dynamic.damping_f1 must be in (0, dynamic.damping_f2={c.dynamic.damping_f2:g}), "
                          f"got {c.dynamic.damping_f1!r}")


def reference_table() -> str:
    """Markdown table of every key: name, default, unit, allowed range, meaning; for a key of one variant of the
    model, the switch it needs (:data:`ridgedyn.config.inert.RULES`)."""
    from ridgedyn.config.inert import RULES

    when = {name: rule.when for rule in RULES for name in rule.names()}
    rows = ["| key | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    for sec, cls in SECTIONS.items():
        for f in fields(cls):
            m = f.metadata
            allowed = _range_text(m) if m["kind"] is not bool and not (m["kind"] is str and m["choices"] is None) else "-"
            name = f"{sec}.{f.name}"
            doc = m["doc"] + (f"; read only when {when[name]} (else it must keep its preset's value)" if name in when else "")
            rows.append(f"| `{name}` | `{f.default!r}` | {m['unit']} | {allowed} | {doc} |")
    return "\n".join(rows)
