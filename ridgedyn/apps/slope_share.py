"""What the small-slope contact leaves out of a run's tangential force, estimated from the run's own records.

Both solvers apply the contact forces along -y and x, and Coulomb's law between them (a small-slope contact,
docs/theory/explicit-dynamics.md). On a surface of slope ``z'`` the true normal is tilted by ``atan(z')``, so the
horizontal force on a node also carries the normal force's share ``fn z'``. When every node slides, the modelled
``friction_force`` is ``mu`` times the normal force and vibrates as little as it does, while that share follows the
texture: on the main job's section (steepest slope 0.044, no node sticking in the modal solver) Coulomb's law in the
surface's own frame (``contact.frame = 'surface'``) gave a tangential force with 2.8e3x the 60-500 Hz power of the
small-slope one (its pressure -2.6 %, its mean friction +0.03 %). In a stick-slip run the friction's own vibration
dominates: on the ``dynamic`` preset's random surface the same comparison moved the tangential force's band power by
-3 to -5 %.

:func:`normal_share` rebuilds the left-out share, ``sum_i fn_i(t) z'(x_i - s(t))``, from ``contact_fn``, the contact
nodes' abscissae and the run's surface and scan; :func:`check_friction_spectrum` compares its band power with the
friction force's and warns (:class:`SmallSlopeForceWarning`) when it exceeds :data:`SHARE_LIMIT` of it. A run with
``contact.frame = 'surface'`` carries the share in its forces and is not checked.
"""
from __future__ import annotations

import warnings

import numpy as np

__all__ = ["SHARE_LIMIT", "SmallSlopeForceWarning", "normal_share", "check_friction_spectrum"]

#: the left-out share's band power, as a fraction of the friction force's, above which a friction-force spectrum warns
#: (the first-order estimate gave 0.045 on the stick-slip ``dynamic`` case, whose band moved 3-5 % with the
#: surface-frame law, and 2.3e3 on 50 ms of the main job's section, whose band grew 2.45e3x)
SHARE_LIMIT = 0.1


class SmallSlopeForceWarning(UserWarning):
    """A friction-force spectrum lacks the normal force's share along x, which this run's texture makes dominant."""


def normal_share(ds, cfg) -> np.ndarray | None:
    """``sum_i fn_i(t) z'(x_i - s(t))`` (N, one value per sample) of a dynamic run, or None when it cannot be formed
    (no ``contact_fn``, a flat surface, no configuration), or when the run applied Coulomb's law in the surface's
    frame (``contact.frame = 'surface'``): its ``friction_force`` carries the share already.

    Parameters
    ----------
    ds : xarray.Dataset
        The run file (``contact_fn`` (n_samples, n_contact), coordinate ``contact_x`` (m), ``time`` (s)).
    cfg : Config
        The run's configuration (its surface and scan).
    """
    if cfg is None or cfg.surface.kind == "flat" or cfg.contact.frame != "small_slope" or "contact_fn" not in ds or "contact_x" not in ds.coords:
        return None
    from ridgedyn.physics.scan import scan_of
    from ridgedyn.physics.surfaces import make_surface

    surf = make_surface(cfg.surface)
    t = np.asarray(ds["time"].values, dtype=float)
    s = np.asarray(scan_of(cfg).position(t), dtype=float)
    xi = np.asarray(ds["contact_x"].values, dtype=float)[None, :] - s[:, None]
    return np.sum(np.asarray(ds["contact_fn"].values, dtype=float) * surf.slope_np(xi), axis=1)


def check_friction_spectrum(ds, cfg, spectrum_cfg, friction_band_power: float, stacklevel: int = 3) -> float | None:
    """The left-out share's band power over the friction force's (None when it cannot be formed), with a
    :class:`SmallSlopeForceWarning` above :data:`SHARE_LIMIT`.

    ``spectrum_cfg`` is the ``[spectrum]`` section the friction force was analysed with (band, Welch settings, start,
    sensor), so that both powers are measured alike.
    """
    from ridgedyn.analysis.spectra import analyze

    share = normal_share(ds, cfg)
    if share is None:
        return None
    fs = 1.0 / float(ds["time"].values[1] - ds["time"].values[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the friction force's own analysis has said what applies to both
        bp = analyze(share, fs, spectrum_cfg)["band_power"]
    ratio = bp / friction_band_power if friction_band_power > 0 else float("inf")
    if ratio > SHARE_LIMIT:
        lo, hi = spectrum_cfg.band_low, spectrum_cfg.band_high
        warnings.warn(SmallSlopeForceWarning(
            f"friction_force is the friction alone, applied along x (a small-slope contact): the normal force's share "
            f"along x on this texture, sum fn z', which a measured tangential force would carry, has {ratio:.3g}x its "
            f"{lo:g}-{hi:g} Hz power in this run, so this spectrum is not a tangential force's; the pressure and the "
            f"normal force are not affected at this order (docs/theory/explicit-dynamics.md); contact.frame = 'surface' "
            f"applies the law in the surface's frame"), stacklevel=stacklevel)
    return float(ratio)
