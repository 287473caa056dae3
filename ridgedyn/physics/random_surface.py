"""The Gaussian, periodic, self-affine random surface (``surface.kind = "random"``): its Fourier modes, the exact
series, and the table the solvers read it from.

The profile is a Fourier series over the harmonics of its length between two cut-off wavelengths; the table holds
the series' heights at ``surface.points_per_lambda_min`` points per shortest wavelength and is read through the C1
interpolant of :class:`ridgedyn.physics.surfaces.Surface`. docs/theory/surfaces.md gives the table's convergence
to the series and what its resolution does to the dynamic outputs.
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ridgedyn.config import ConfigError, SurfaceConfig
from ridgedyn.physics.surfaces import Surface

#: Default table points per shortest wavelength of a random profile (``surface.points_per_lambda_min``).
POINTS_PER_LAMBDA_MIN: int = SurfaceConfig.points_per_lambda_min


def selfaffine_modes(rms: float, hurst: float, lambda_min: float, lambda_max: float, length: float,
                     seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The Fourier modes of the Gaussian, periodic, self-affine random profile :func:`random_selfaffine` tabulates.

    The profile is ``z(xi) = sum_k a_k cos(q_k xi + phi_k)`` over the harmonics ``q_k = 2 pi k / length`` with
    ``2 pi / lambda_max <= q_k <= 2 pi / lambda_min``: amplitudes ``a_k ~ q_k^-(1 + 2 H) / 2`` (the power spectrum
    ``C(q) ~ q^-(1 + 2 H)`` of a 1D cut of a self-affine fractal with Hurst exponent ``H``), scaled to the exact
    ``rms``, and phases ``phi_k`` uniform from ``numpy.random.default_rng(seed)`` (the ``k``-th draw, so the modes
    do not depend on how finely the profile is tabulated).

    Parameters
    ----------
    rms : float
        Root-mean-square height (m).
    hurst : float
        Hurst exponent in (0, 1].
    lambda_min, lambda_max : float
        Short and long cut-off wavelengths (m), ``lambda_min < lambda_max <= length``.
    length : float
        Period of the profile (m).
    seed : int

    Returns
    -------
    q : ndarray, shape (m,)
        Wavenumbers (rad/m).
    a : ndarray, shape (m,)
        Amplitudes (m); ``sqrt(sum(a**2) / 2) == rms``.
    phi : ndarray, shape (m,)
        Phases (rad).
    """
    check_band(lambda_min, lambda_max, length)
    k_lo = int(np.ceil(length / lambda_max * (1 - 1e-12)))
    k_hi = int(np.floor(length / lambda_min * (1 + 1e-12)))
    k = np.arange(k_lo, k_hi + 1)
    q = 2 * np.pi * k / length
    a = q ** (-(1 + 2 * hurst) / 2)
    phi = np.random.default_rng(seed).uniform(0, 2 * np.pi, k_hi + 1)[k_lo:]
    norm = np.sqrt(np.sum(a**2) / 2)
    return q, (a * (rms / norm) if norm > 0 else a), phi


def check_band(lambda_min: float, lambda_max: float, length: float) -> None:
    """Refuse cut-offs that are not ``0 < lambda_min < lambda_max <= length`` (m), naming the ``surface`` key."""
    if not 0 < lambda_min < lambda_max:
        raise ConfigError(f"surface.lambda_min must be in (0, surface.lambda_max={lambda_max:g}), got {lambda_min!r}")
    if lambda_max > length:
        raise ConfigError(f"surface.lambda_max must be in (surface.lambda_min, surface.length={length:g}], got {lambda_max!r}")


def fourier_height(modes: tuple[np.ndarray, np.ndarray, np.ndarray], xi) -> tuple[np.ndarray, np.ndarray]:
    """``(z, dz/dxi)``: the height (m) and slope (-) of the Fourier series ``modes`` (:func:`selfaffine_modes`) at
    ``xi`` (m, any shape), summed exactly: the profile a table of it interpolates."""
    q, a, phi = modes
    arg = np.asarray(xi, dtype=float)[..., None] * q + phi
    return np.sum(a * np.cos(arg), axis=-1), -np.sum(a * q * np.sin(arg), axis=-1)


def random_selfaffine(rms: float, hurst: float, lambda_min: float, lambda_max: float, length: float,
                      seed: int = 0, points_per_lambda_min: int = POINTS_PER_LAMBDA_MIN) -> Surface:
    """Gaussian, periodic, self-affine random profile (:func:`selfaffine_modes`), tabulated.

    The table has at least ``points_per_lambda_min`` points per ``lambda_min`` over the ``length``, rounded up to a
    power of two (the inverse FFT that sums the modes on it); each point is the Fourier series' height there, so a
    finer table is the same profile, interpolated more closely.

    Parameters
    ----------
    rms, hurst, lambda_min, lambda_max, length, seed
        As :func:`selfaffine_modes`.
    points_per_lambda_min : int
        Table points per shortest wavelength, in the range ``surface.points_per_lambda_min`` declares.
    """
    points_per_lambda_min = SurfaceConfig.check("points_per_lambda_min", points_per_lambda_min)
    q, a, phi = selfaffine_modes(rms, hurst, lambda_min, lambda_max, length, seed)
    n = table_points(length, lambda_min, points_per_lambda_min)
    k = np.rint(q * length / (2 * np.pi)).astype(int)
    spec = np.zeros(n // 2 + 1, dtype=complex)
    spec[k] = a * np.exp(1j * phi) * (n / 2)     # irfft's 1/n, and the two conjugate halves of each cosine
    return Surface(0.0, length / n, jnp.asarray(np.fft.irfft(spec, n)))


def table_points(length: float, lambda_min: float, points_per_lambda_min: int) -> int:
    """Points of a random profile's table (:func:`random_selfaffine`): ``points_per_lambda_min * length /
    lambda_min`` rounded up to a power of two."""
    return int(2 ** np.ceil(np.log2(points_per_lambda_min * length / lambda_min)))
