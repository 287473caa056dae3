"""Small strain: how far the skin may be compressed before its linear elastic law stops holding.

The skin is linear elastic (small strain). Its compression is measured against the ridged slab's height
``h = geometry.skin_thickness + geometry.ridge_height`` (1.786 mm by default):

- in displacement control the indentation is an input, checked before the run (:func:`check_strain`):
  refused above :data:`MAX_NOMINAL_STRAIN` of ``h``, warned above :data:`WARN_NOMINAL_STRAIN`;
- in force control it is an outcome of the load, so a dynamic run checks it as it goes
  (:func:`over_compressed`): a run whose skin is compressed by more than :data:`MAX_NOMINAL_STRAIN` of ``h``
  stops there, its samples kept, with a message naming ``loading.normal_force``. Between 5 and 20 % a force-controlled
  run is not warned: the main job's section sits at 5.5 % (its core moves 99 um), which the docs state. Every run's
  ``summary.json`` gives its largest compression instead (``max_compression``, :func:`compression_share`).

For scale, an incompressible neo-Hookean solid in uniaxial compression carries 5.3 % more nominal stress than the
linear law at 5 % strain, 11.5 % more at 10 % and 27 % more at 20 %.
"""
from __future__ import annotations

import warnings

import numpy as np

from ridgedyn.config import Config, ConfigError

__all__ = ["MAX_NOMINAL_STRAIN", "WARN_NOMINAL_STRAIN", "LargeStrainWarning", "slab_height", "check_strain",
           "skin_compression", "compression_share", "over_compressed"]

#: An indentation of more than this share of the slab's height is refused (a 1 mm indentation of the 1.79 mm default
#: slab, 56 %, had run at 579 N with every contact node touching, as if linear elasticity held there), and a
#: force-controlled run stops when its skin is compressed by more (2 N on the main job's section, 27x its load,
#: compressed it by 429 % and reported a 20 N mean force with an energy balance of 4e-13, as if it held).
MAX_NOMINAL_STRAIN = 0.2
#: An indentation of more than this share of the slab's height warns (:class:`LargeStrainWarning`).
WARN_NOMINAL_STRAIN = 0.05


class LargeStrainWarning(UserWarning):
    """The prescribed indentation compresses the slab beyond a few per cent, where a small-strain model loses accuracy."""


def slab_height(cfg: Config) -> float:
    """``geometry.skin_thickness + geometry.ridge_height`` (m): the height the compression is measured against."""
    return cfg.geometry.skin_thickness + cfg.geometry.ridge_height


def check_strain(cfg: Config) -> None:
    """``loading.indentation`` against the ridged slab's height: refused above :data:`MAX_NOMINAL_STRAIN` of it,
    warned (:class:`LargeStrainWarning`) above :data:`WARN_NOMINAL_STRAIN`."""
    h = slab_height(cfg)
    strain = cfg.loading.indentation / h
    if strain > MAX_NOMINAL_STRAIN:
        raise ConfigError(f"loading.indentation must be in [0, {MAX_NOMINAL_STRAIN * h:.6g}] m ({MAX_NOMINAL_STRAIN:.0%} "
                          f"of the slab's height geometry.skin_thickness + geometry.ridge_height = {h:.6g} m: the skin "
                          f"is linear elastic, small strain), got {cfg.loading.indentation!r} ({strain:.0%})")
    if strain > WARN_NOMINAL_STRAIN:
        warnings.warn(f"loading.indentation = {cfg.loading.indentation:g} m compresses the slab by {strain:.1%} of its "
                      f"height ({h:.4g} m); the skin is linear elastic (small strain), accurate to a few per cent of "
                      f"strain", LargeStrainWarning, stacklevel=3)


def skin_compression(cfg: Config, core_position, pressure) -> np.ndarray:
    """The skin's compression (m) in force control, from a run's samples.

    The mean displacement of the skin's inner face towards the surface: the rigid core's (``core_position``) on a
    rigid core, less the fluid layer's thinning ``t_f p / K_f`` on a fluid one (``pressure`` is then the fluid's).

    Parameters
    ----------
    cfg : Config
    core_position, pressure : array_like, shape (n,)
        The run's ``core_position`` (m) and ``pressure`` (Pa) samples.
    """
    u = np.asarray(core_position, dtype=float)
    if cfg.core.model == "fluid":
        u = u - cfg.core.fluid_thickness * np.asarray(pressure, dtype=float) / cfg.core.fluid_bulk_modulus
    return u


def compression_share(cfg: Config, core_position, pressure) -> float:
    """The skin's largest compression over a run, as a share (-) of the slab's height (:func:`slab_height`).

    In force control the largest :func:`skin_compression` of the run's samples (NaN if a sample is NaN, 0 for no
    samples); in displacement control the prescribed ``loading.indentation``. A force-controlled run between
    :data:`WARN_NOMINAL_STRAIN` and :data:`MAX_NOMINAL_STRAIN` is not warned, so its ``summary.json`` reports this
    (``max_compression``) for the reader to weigh.

    Parameters
    ----------
    cfg : Config
    core_position, pressure : array_like, shape (n,)
        The run's ``core_position`` (m) and ``pressure`` (Pa) samples.
    """
    h = slab_height(cfg)
    if cfg.loading.mode != "force":
        return float(cfg.loading.indentation / h)
    c = skin_compression(cfg, core_position, pressure)
    if c.size == 0:
        return 0.0
    return float(np.max(c) / h) if np.all(np.isfinite(c)) else float("nan")


def over_compressed(cfg: Config, samples: dict) -> tuple[int, str] | None:
    """``(sample, message)`` of the first sample whose skin is compressed beyond :data:`MAX_NOMINAL_STRAIN` of the
    slab in force control, else None (and always None in displacement control, checked before the run).

    Parameters
    ----------
    cfg : Config
    samples : dict
        A run's samples: ``core_position`` (m), ``pressure`` (Pa) and ``normal_force`` (N), each (n,).
    """
    if cfg.loading.mode != "force" or np.size(samples["core_position"]) == 0:
        return None
    h = slab_height(cfg)
    c = skin_compression(cfg, samples["core_position"], samples["pressure"])
    over = np.nonzero(~(c <= MAX_NOMINAL_STRAIN * h))[0]   # NaN counts as over: the run has failed anyway
    if over.size == 0:
        return None
    i = int(over[0])
    fn = float(np.asarray(samples["normal_force"])[i])
    return i, (f"the skin is compressed by {c[i]:.4g} m, {c[i] / h:.1%} of the slab's height (geometry.skin_thickness + "
               f"geometry.ridge_height = {h:.6g} m), beyond the {MAX_NOMINAL_STRAIN:.0%} a linear elastic (small "
               f"strain) skin holds for, under a contact force of {fn:.4g} N: lower loading.normal_force = "
               f"{cfg.loading.normal_force:g} N below about that")
