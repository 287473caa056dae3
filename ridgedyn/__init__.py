"""ridgedyn: finite element simulation of fingerprint-ridged skin sliding over textures.

The shared core (configuration, geometry, mesh, P2 elasticity) is imported
eagerly; the heavier parts (JAX dynamics, spectra, sweeps) are re-exported
lazily (PEP 562), so ``import ridgedyn`` and the CLI start fast. The thesis
cascade lives in the sibling package :mod:`quasistatic`.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

from .config import PRESETS, Config, ConfigError, load_config  # noqa: E402
from .fe import (  # noqa: E402
    Condensed,
    FEModel,
    assemble_elasticity,
    condense,
    hrz_lumping,
    max_angular_frequency,
    natural_frequencies,
    reaction,
)
from .geometry import RidgeGeometry  # noqa: E402
from .mesh import SkinMesh, build_mesh  # noqa: E402
from .model import SkinModel, build_model  # noqa: E402

#: Lazily re-exported public names: name -> defining module.
_LAZY = {
    # dynamics
    "FrictionLaw": "contact", "rayleigh_coefficients": "damping", "stable_time_step": "damping",
    "NumericalBlowUp": "dynamics", "RunInterrupted": "dynamics", "build_setup": "dynamics",
    "run_batch": "dynamics", "run_dynamic": "dynamics", "summarize": "dynamics",
    "ScanProtocol": "scan", "make_scan": "scan", "Surface": "surfaces", "make_surface": "surfaces",
    "shortest_wavelength": "surfaces", "SurfaceSamplingWarning": "dynamic_setup",
    "check_surface_sampling": "dynamic_setup", "MassScaling": "mass_scaling",
    "scale_to_time_step": "mass_scaling", "element_frequencies": "mass_scaling",
    # spectra
    "FFTEngineWarning": "fft", "active_engine": "fft", "fft_engine": "fft", "PacinianCurve": "pacinian",
    "SensorSpec": "sensor_model", "apply_sensor": "sensor_model", "Signal": "signals", "load_signal": "signals",
    "BANDS": "spectra", "analyze": "spectra", "band_power": "spectra", "find_peaks": "spectra",
    "harmonics": "spectra", "pacinian_weighted_power": "spectra", "psd": "spectra",
    "spectral_centroid": "spectra", "spectrogram": "spectra", "total_power": "spectra",
    # sweeps and export
    "animate_run": "animate", "make_executor": "executors", "export_run": "export", "load_run": "export",
    "stress_operators": "export", "RUNNERS": "sweep", "SweepPoint": "sweep", "SweepResult": "sweep",
    "build_points": "sweep", "combine_points": "sweep", "parse_param": "sweep", "register_runner": "sweep",
    "run_sweep": "sweep",
}

__all__ = [
    "__version__",
    "Config", "ConfigError", "PRESETS", "load_config",
    "RidgeGeometry", "SkinMesh", "build_mesh", "SkinModel", "build_model",
    "FEModel", "Condensed", "assemble_elasticity", "condense", "hrz_lumping",
    "natural_frequencies", "max_angular_frequency", "reaction",
    *_LAZY,
]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ridgedyn' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
