"""Rigid surface profiles under the skin: flat, sinusoidal grating, random self-affine, measured file.

A profile is a height ``z(xi)`` (m) over the surface's own material coordinate
``xi`` (m). ``z > 0`` is a bump towards the skin. The surface translates
rigidly: at time ``t`` its material point ``xi`` sits at ``x = xi + s(t)``
(``s`` from :mod:`ridgedyn.physics.scan`).

Every profile is tabulated on a uniform grid and evaluated by cubic Hermite
interpolation with Catmull-Rom tangents (periodically for ``sine`` and ``random``),
so the same :class:`Surface` object is used from NumPy (tests, figures) and from
JAX (the time loop). The interpolant passes through the table's heights and its
slope is continuous. A piecewise-linear table has a corner at every sample, and a
node pressed onto a corner stalls the modal solver's Newton iteration: the
solution sits on the kink, where neither segment's slope gives a step that lands
on it (docs/theory/modal.md, "Steps that stopped at the iteration limit"). The
random profile is a Fourier series, tabulated finely enough that its slope is
read to 0.1 % (``surface.points_per_lambda_min``; docs/theory/surfaces.md).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ridgedyn.config import ConfigError, SurfaceConfig


class Surface(eqx.Module):
    """Tabulated surface height.

    Attributes
    ----------
    x0 : float
        Material coordinate of the first sample (m).
    dx : float
        Sample spacing (m).
    z : array, shape (n,)
        Heights (m), positive towards the skin.
    periodic : bool
        Wrap around with period ``n * dx`` (else clamp at the ends).
    """

    x0: jnp.ndarray = eqx.field(converter=jnp.asarray)
    dx: jnp.ndarray = eqx.field(converter=jnp.asarray)
    z: jnp.ndarray = eqx.field(converter=jnp.asarray)
    periodic: bool = eqx.field(static=True, default=True)

    @property
    def period(self) -> float:
        return float(self.dx) * self.z.shape[0]

    def height(self, xi):
        """Height (m) at material coordinates ``xi`` (m), any shape; JAX-traceable.

        Cubic Hermite interpolation of the table with Catmull-Rom tangents ``(z[i+1] - z[i-1]) / 2``
        (:func:`hermite`): it passes through every sample and its slope is continuous. A clamped table's end pieces
        take the end segments' slopes as the end tangents, and it holds its end heights beyond its ends.
        """
        i, w = _piece(self, xi)
        return hermite(*_neighbours(jnp, self.z, i, self.periodic), w)

    def height_np(self, xi) -> np.ndarray:
        """NumPy version of :meth:`height`."""
        return np.asarray(self.height(jnp.asarray(xi, dtype=jnp.float64)))

    def slope(self, xi):
        """Slope ``dz/dxi`` (-) at ``xi`` (m), any shape: the derivative of :meth:`height` (0 beyond the ends of a
        clamped table); JAX-traceable (:func:`profile_slope`)."""
        return profile_slope(self.height, xi)

    def slope_np(self, xi) -> np.ndarray:
        """NumPy version of :meth:`slope`."""
        return np.asarray(self.slope(jnp.asarray(xi, dtype=jnp.float64)))


def _piece(surf: Surface, xi):
    """``(i, w)``: the table's piece ``i`` (int) under the material coordinates ``xi`` (m), and the fraction ``w`` in
    [0, 1] of the way along it; wrapped on a periodic table, held at the end pieces' ends on a clamped one."""
    s = (jnp.asarray(xi) - surf.x0) / surf.dx
    n = surf.z.shape[0]
    if surf.periodic:
        s = jnp.mod(s, n)
        i = jnp.clip(jnp.floor(s).astype(jnp.int32), 0, n - 1)
    else:
        s = jnp.clip(s, 0.0, n - 1.0)
        i = jnp.clip(jnp.floor(s).astype(jnp.int32), 0, n - 2)
    return i, s - i


def linear_height(surf: Surface, xi):
    """The height (m) of ``surf``'s table interpolated *linearly* at ``xi`` (m): how :meth:`Surface.height` evaluated
    profiles before it became C1 (2026-12-25). Kept to compare with results computed that way (patch it in as
    ``Surface.height``); no solver uses it."""
    i, w = _piece(surf, xi)
    _, z1, z2, _ = _neighbours(jnp, surf.z, i, surf.periodic)
    return (1 - w) * z1 + w * z2


def _neighbours(xp, z, i, periodic: bool):
    """The samples ``z[i - 1], z[i], z[i + 1], z[i + 2]`` of the pieces ``i`` (any int array), with ``xp`` the array
    module (``numpy`` or ``jax.numpy``): wrapped on a periodic table; on a clamped one, the points outside it
    continue its end segments (``2 z[0] - z[1]``, ``2 z[-1] - z[-2]``), so an end tangent is the end segment's slope.

    The four are read in one gather of shape ``i.shape + (4,)``: four gathers of ``i``'s shape made the explicit
    step 1.34x dearer on the default mesh (docs/performance/index.md)."""
    n = z.shape[0]
    i = xp.asarray(i)
    j = i[..., None] + xp.arange(-1, 3, dtype=i.dtype)
    if periodic:
        zz = z[j % n]
    else:
        zz = xp.where(j < 0, 2 * z[0] - z[1], xp.where(j > n - 1, 2 * z[n - 1] - z[n - 2], z[xp.clip(j, 0, n - 1)]))
    return tuple(zz[..., k] for k in range(4))


def hermite(z0, z1, z2, z3, w):
    """The cubic Hermite interpolant between samples ``z1`` and ``z2`` with Catmull-Rom tangents, at the fraction
    ``w`` in [0, 1] of the way (arrays of one shape, any units).

    The tangents ``(z2 - z0) / 2`` and ``(z3 - z1) / 2`` (per sample spacing) are those of the neighbouring
    samples ``z0`` and ``z3``, so adjacent pieces meet with the same slope. On a sine of ``N >= 16`` samples per
    wavelength the height is within ``(2 pi / N)^3 / 60`` of the amplitude, and the slope within
    ``(2 pi / N)^2 / 6`` of its peak (``tests/test_surfaces.py`` measures both).
    """
    m1, m2 = (z2 - z0) / 2, (z3 - z1) / 2
    w2 = w * w
    w3 = w2 * w
    return (2 * w3 - 3 * w2 + 1) * z1 + (w3 - 2 * w2 + w) * m1 + (3 * w2 - 2 * w3) * z2 + (w3 - w2) * m2


def profile_slope(height, xi):
    """``z'(xi)`` of an element-wise profile ``height`` (a callable, m -> m) at ``xi`` (m), by forward-mode
    differentiation: the contact correctors' slope under each node."""
    xi = jnp.asarray(xi)
    return jax.jvp(height, (xi,), (jnp.ones_like(xi),))[1]


def flat() -> Surface:
    """A flat surface (z = 0)."""
    return Surface(0.0, 1.0, jnp.zeros(2))


def sine(amplitude: float, wavelength: float, points_per_wavelength: int = 1024) -> Surface:
    """Sinusoidal grating ``z = amplitude * sin(2 pi xi / wavelength)``.

    The interpolated table (:func:`hermite`) is within ``(2 pi / N)^3 / 60`` of the amplitude in height (3.9e-9
    at the default ``N`` = 1024 points per wavelength) and ``(2 pi / N)^2 / 6`` in slope (6.3e-6), relative.
    """
    n = int(points_per_wavelength)
    xi = np.arange(n) * (wavelength / n)
    return Surface(0.0, wavelength / n, jnp.asarray(amplitude * np.sin(2 * np.pi * xi / wavelength)))


#: Largest peak-to-valley height (m) and x span (m) a measured profile may have: beyond them the
#: numbers are almost certainly not metres (a profile in um or mm read as m).
MAX_PROFILE_HEIGHT = 1e-2
MAX_PROFILE_SPAN = 1.0

#: Largest number of points of a profile's uniform table (a measured profile's resampling, a random one's table).
MAX_TABLE_POINTS = 1 << 24


class ProfileFillWarning(UserWarning):
    """Missing heights of a measured profile were filled by interpolation (``surface.fill``)."""


def from_file(path: str | Path, fill: str = "none") -> Surface:
    """Measured profile: a CSV of ``x, z`` in metres (``#`` comments, optional header), resampled uniformly.

    The rows must be in increasing x. Outside the measured range the height is held at the end
    values. Refused with :class:`ConfigError` naming the file and the line: a NaN, infinite or empty
    value (unless ``fill = "interpolate"``, which fills missing heights linearly from their
    neighbours and warns with the count), rows of more than two columns, x not increasing, fewer than two rows,
    numbers implausible in metres (a peak-to-valley height above :data:`MAX_PROFILE_HEIGHT` or an x span above
    :data:`MAX_PROFILE_SPAN`), or a sample spacing so fine that the uniform table would exceed
    :data:`MAX_TABLE_POINTS` points.

    Parameters
    ----------
    path : path
    fill : {"none", "interpolate"}
        ``surface.fill``.
    """
    from ridgedyn.files import read_csv

    label = f"surface.file {str(path)!r}"
    t = read_csv(path, 2, ConfigError, label)
    if t.width > 2:   # x, y, z or x, z, intensity: reading the first two as x, z would be another profile
        raise ConfigError(f"{label} has rows of {t.width} columns; a profile has two, x and z (m): keep those")
    x, z = t.data[:, 0].copy(), t.data[:, 1].copy()
    bad_x = t.first_nonfinite(0)
    if bad_x is not None:
        raise ConfigError(f"{label}: line {bad_x[0]} has x = {bad_x[1]}; every x must be a finite number (m)")
    bad_z = t.first_nonfinite(1)
    if bad_z is not None:
        missing = ~np.isfinite(z)
        if fill != "interpolate" or missing.all():
            raise ConfigError(f"{label}: line {bad_z[0]} has z = {bad_z[1]} ({int(missing.sum())} such row(s)); "
                              f"remove them or set surface.fill = 'interpolate' to fill them from their neighbours")
    if x.size < 2:
        raise ConfigError(f"{label} must hold at least two rows of x,z numbers")
    step = np.diff(x)
    if np.any(step <= 0):
        i = int(np.nonzero(step <= 0)[0][0])
        raise ConfigError(f"{label}: x must increase from row to row: line {t.lines[i + 1]} has x = {float(x[i + 1])!r} "
                          f"after {float(x[i])!r} on line {t.lines[i]}")
    if bad_z is not None:
        missing = ~np.isfinite(z)
        z[missing] = np.interp(x[missing], x[~missing], z[~missing])
        warnings.warn(f"{label}: filled {int(missing.sum())} missing height(s) by linear interpolation "
                      f"(surface.fill = 'interpolate')", ProfileFillWarning, stacklevel=2)
    span, ptv = float(x[-1] - x[0]), float(z.max() - z.min())
    if ptv > MAX_PROFILE_HEIGHT or span > MAX_PROFILE_SPAN:
        raise ConfigError(f"{label}: heights span {ptv:.4g} m over an x span of {span:.4g} m; the file is read in "
                          f"metres (at most {MAX_PROFILE_HEIGHT:g} m of height and {MAX_PROFILE_SPAN:g} m of x): "
                          f"convert a profile in um or mm (x 1e-6, x 1e-3)")
    dx = float(np.min(step))
    n = int(np.floor(span / dx)) + 1 if span / dx < MAX_TABLE_POINTS else MAX_TABLE_POINTS + 1
    if n > MAX_TABLE_POINTS:
        raise ConfigError(f"{label}: the finest x spacing ({dx:.3g} m) over {span:.3g} m would need more than "
                          f"{MAX_TABLE_POINTS} table points; resample the profile more coarsely")
    xs = x[0] + dx * np.arange(n)
    return Surface(float(x[0]), dx, jnp.asarray(np.interp(xs, x, z)), periodic=False)


#: steepest profile slope |dz/dx| above which a run warns (:class:`SurfaceSlopeWarning`) / is refused. The contact
#: forces act along -y and x (a small-slope model): at slope s the true normal is atan(s) off -y, so the x force
#: lacks the normal force's share s Fn (10 % of Fn at 0.1, half of it at 0.5, more than the friction itself for
#: mu < 0.5) and the vertical force the friction's share mu s Fn. The pressure moved by a few per cent with Coulomb's
#: law in the surface's frame on the textures measured (docs/theory/explicit-dynamics.md); the friction force's
#: spectrum can lack its dominant part at any slope (:mod:`ridgedyn.apps.slope_share`).
WARN_SLOPE = 0.1
MAX_SLOPE = 0.5


class SurfaceSlopeWarning(UserWarning):
    """The profile is steeper than the small-slope contact model holds well (:data:`WARN_SLOPE`)."""


def steepest_slope(surf: Surface) -> tuple[float, float]:
    """``(|dz/dx|, x)``: the steepest slope of the interpolated profile (:meth:`Surface.height`) and the material
    coordinate (m) where it is.

    On each piece the slope is a quadratic in the fraction ``w``: its largest magnitude is at an end or at its
    vertex, which are all evaluated.
    """
    z = np.asarray(surf.z, dtype=float)
    k = np.arange(z.size) if surf.periodic else np.arange(z.size - 1)
    z0, z1, z2, z3 = _neighbours(np, z, k, surf.periodic)
    m1, m2 = (z2 - z0) / 2, (z3 - z1) / 2
    a, b = 6 * z1 + 3 * m1 - 6 * z2 + 3 * m2, -6 * z1 - 4 * m1 + 6 * z2 - 2 * m2   # dz/dw = a w^2 + b w + m1
    with np.errstate(divide="ignore", invalid="ignore"):
        wv = np.where(a != 0, np.clip(-b / (2 * a), 0.0, 1.0), 0.0)
    w = np.stack([np.zeros_like(wv), np.ones_like(wv), wv])
    d = np.abs(a * w * w + b * w + m1) / float(surf.dx)
    j, i = np.unravel_index(int(np.argmax(d)), d.shape)
    return float(d[j, i]), float(surf.x0) + (k[i] + w[j, i]) * float(surf.dx)


def check_slope(cfg: SurfaceConfig, surf: Surface, frame: str = "small_slope") -> float:
    """Refuse a profile steeper than :data:`MAX_SLOPE`; with the small-slope contact (``frame``, ``contact.frame``)
    warn above :data:`WARN_SLOPE`; return the steepest slope.

    The refusal names the key that sets the slope and the largest value it may take: ``surface.amplitude`` (the
    sine's slope is ``2 pi amplitude / wavelength``), ``surface.rms`` (the random profile's slope is proportional to
    it) or ``surface.file``.
    """
    slope, where = steepest_slope(surf)
    if slope > MAX_SLOPE:
        why = (f"the profile's steepest slope |dz/dx| is {slope:.3g}, above {MAX_SLOPE:g}: " +
               ("the contact forces act along -y and x, a small-slope model" if frame == "small_slope" else
                "the contact gap is measured along y and the nodes' spacing resolves gentle profiles"))
        if cfg.kind == "sine":
            raise ConfigError(f"surface.amplitude must be in [0, {cfg.amplitude * MAX_SLOPE / slope:.4g}] m for "
                              f"surface.wavelength = {cfg.wavelength:g} m ({why}), got {cfg.amplitude!r}")
        if cfg.kind == "random":
            raise ConfigError(f"surface.rms must be in [0, {cfg.rms * MAX_SLOPE / slope:.4g}] m for this spectrum "
                              f"(surface.lambda_min = {cfg.lambda_min:g} m; {why}), got {cfg.rms!r}")
        raise ConfigError(f"surface.file {cfg.file!r}: {why}; it is at x = {where:.6g} m (heights must be in metres)")
    if slope > WARN_SLOPE and frame == "small_slope":
        warnings.warn(f"the surface's steepest slope |dz/dx| is {slope:.3g} (at x = {where:.6g} m): the contact forces "
                      f"act along -y and x (a small-slope model), so the friction force lacks up to {slope:.2g} Fn of "
                      f"the normal force's share along x, and the vertical force up to mu {slope:.2g} Fn of the "
                      f"friction's share along y (contact.frame = 'surface' applies the law in the surface's frame)",
                      SurfaceSlopeWarning, stacklevel=3)
    return slope


def shortest_wavelength(cfg: SurfaceConfig) -> float | None:
    """Shortest wavelength (m) in the profile of ``cfg``: the sine's, the random surface's ``lambda_min``; else None."""
    if cfg.kind == "sine":
        return cfg.wavelength
    if cfg.kind == "random":
        return cfg.lambda_min
    return None


def make_surface(cfg: SurfaceConfig) -> Surface:
    """Build the surface described by the ``[surface]`` section."""
    if cfg.kind == "flat":
        return flat()
    if cfg.kind == "sine":
        return sine(cfg.amplitude, cfg.wavelength)
    if cfg.kind == "random":
        from ridgedyn.physics.random_surface import random_selfaffine

        return random_selfaffine(cfg.rms, cfg.hurst, cfg.lambda_min, cfg.lambda_max, cfg.length, cfg.seed,
                                 cfg.points_per_lambda_min)
    if cfg.kind == "file":
        if not cfg.file:
            raise ConfigError("surface.file must name a CSV of x,z when surface.kind = 'file', got ''")
        return from_file(cfg.file, cfg.fill)
    raise ConfigError(f"surface.kind must be one of flat, sine, random, file, got {cfg.kind!r}")  # pragma: no cover
