"""ridgedyn: finite element simulation of fingerprint-ridged skin sliding over textures.

The package is layered; each layer imports only from the layers above it in this list
(an import-linter contract in the test suite enforces it):

1. foundation: :mod:`ridgedyn.errors`, :mod:`ridgedyn.interrupts`, :mod:`ridgedyn.files`, :mod:`ridgedyn.config`
2. :mod:`ridgedyn.fem`: geometry, mesh, P2 assembly, the skin model
3. :mod:`ridgedyn.physics`: contact and friction laws, damping, surfaces, scans, sensors, the Prony skin, the fluid core
4. solvers: the top-level package :mod:`quasistatic` (the thesis cascade) and :mod:`ridgedyn.solvers`
5. :mod:`ridgedyn.results`: netCDF datasets, export
6. :mod:`ridgedyn.analysis`: spectra, Pacinian weighting, the BioTac-like channel
7. :mod:`ridgedyn.apps` (sweeps, plots, the thesis reproduction) and :mod:`ridgedyn.cli`

The foundation is imported eagerly; the other public names below are re-exported lazily
(PEP 562), so ``import ridgedyn`` and the command line start fast.

Importing ridgedyn changes no global state of the host process. The explicit dynamics needs JAX in
64-bit mode: the command line switches it on; a Python user calls :func:`enable_x64` (or sets the
environment variable ``JAX_ENABLE_X64=1``) before creating JAX arrays, otherwise
:func:`~ridgedyn.solvers.run.run_dynamic` refuses to start with a message saying so. Figures are
drawn with whatever matplotlib backend the host has chosen (the command line uses ``Agg``).
"""
from __future__ import annotations

import importlib

from ridgedyn._version import __version__
from ridgedyn.config import PRESETS, Config, load_config
from ridgedyn.errors import ConfigError, NumericalBlowUp, OutputError, RunInterrupted, UsageError

def enable_x64() -> None:
    """Switch JAX to 64-bit floats (``jax_enable_x64``), which the explicit dynamics needs.

    A process-wide setting: call it once, before creating any JAX array.
    """
    import jax

    jax.config.update("jax_enable_x64", True)


def enable_compilation_cache(path=None):
    """Keep compiled JAX programs on disk (JAX's persistent compilation cache), so that a later process running the
    same program loads it instead of compiling it again (4.5-9.4 s of the main job on a 2-core machine). Every program is
    kept, however short its compilation; programs depend on the shapes of a run (mesh, contact candidates, modes,
    chunk length), not on its parameter values, so runs that differ only in those reuse them.

    A process-wide setting, as the command line makes it (there the folder is ``$JAX_COMPILATION_CACHE_DIR`` when set,
    empty to switch the cache off). XLA checks on loading that a program was compiled for this machine's instruction
    set and compiles it again otherwise; results are the same either way.

    Parameters
    ----------
    path : str or path-like, optional
        The folder; default ``xla/`` under :func:`ridgedyn.files.cache_root`.

    Returns
    -------
    pathlib.Path
        The folder used.
    """
    from pathlib import Path

    import jax

    from ridgedyn.files import cache_root

    folder = Path(path) if path is not None else cache_root() / "xla"
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    return folder


#: Lazily re-exported public names, grouped by layer: name -> defining module.
_LAZY = {
    # fem
    "RidgeGeometry": "ridgedyn.fem.geometry",
    "SkinMesh": "ridgedyn.fem.mesh", "build_mesh": "ridgedyn.fem.mesh",
    "FEModel": "ridgedyn.fem.assembly", "Condensed": "ridgedyn.fem.assembly",
    "assemble_elasticity": "ridgedyn.fem.assembly", "condense": "ridgedyn.fem.assembly",
    "hrz_lumping": "ridgedyn.fem.assembly", "natural_frequencies": "ridgedyn.fem.assembly",
    "max_angular_frequency": "ridgedyn.fem.assembly", "reaction": "ridgedyn.fem.assembly",
    "SkinModel": "ridgedyn.fem.model", "build_model": "ridgedyn.fem.model",
    # physics
    "FrictionLaw": "ridgedyn.physics.contact",
    "rayleigh_coefficients": "ridgedyn.physics.damping", "stable_time_step": "ridgedyn.physics.damping",
    "ScanProtocol": "ridgedyn.physics.scan", "make_scan": "ridgedyn.physics.scan",
    "Surface": "ridgedyn.physics.surfaces", "make_surface": "ridgedyn.physics.surfaces",
    "PronySeries": "ridgedyn.physics.viscoelastic", "calibrate_magnitudes": "ridgedyn.physics.viscoelastic",
    "skin_modes": "ridgedyn.physics.fluid_core",
    # solvers
    "build_setup": "ridgedyn.solvers.run", "run_dynamic": "ridgedyn.solvers.run",
    "run_batch": "ridgedyn.solvers.run", "summarize_run": "ridgedyn.solvers.run",
    "SurfaceSamplingWarning": "ridgedyn.solvers.explicit.setup",
    "MassScaling": "ridgedyn.solvers.explicit.mass_scaling",
    "scale_to_time_step": "ridgedyn.solvers.explicit.mass_scaling",
    # results
    "write_netcdf": "ridgedyn.results.io", "read_netcdf": "ridgedyn.results.io",
    "export_run": "ridgedyn.results.export",
    # analysis
    "PacinianCurve": "ridgedyn.analysis.pacinian", "SensorSpec": "ridgedyn.analysis.sensor_model",
    "analyze_spectrum": "ridgedyn.analysis.spectra", "load_signal": "ridgedyn.analysis.signals",
    "BANDS": "ridgedyn.analysis.spectra",
    # apps
    "run_sweep": "ridgedyn.apps.sweep", "SweepResult": "ridgedyn.apps.sweep",
}

#: names whose defining module calls them differently
_RENAMED = {"summarize_run": "summarize", "analyze_spectrum": "analyze"}

__all__ = [
    "__version__", "Config", "PRESETS", "load_config", "enable_x64", "enable_compilation_cache",
    "ConfigError", "UsageError", "OutputError", "NumericalBlowUp", "RunInterrupted",
    *_LAZY,
]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), _RENAMED.get(name, name))
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ridgedyn' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
