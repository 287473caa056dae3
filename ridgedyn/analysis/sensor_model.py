"""A BioTac-like dynamic-pressure channel: resample to the sensor rate, then band-pass.

The BioTac's PAC channel (Fishel & Loeb, BioRob 2012) is the AC-coupled,
band-limited output of a pressure transducer in the rigid core, sampled at
about 2.2 kHz. The band often quoted, ~10-1040 Hz, is **unverified**; the
defaults here (``spectrum.sensor_band_low`` = 10 Hz, ``sensor_band_high`` =
1000 Hz, kept below the 1100 Hz Nyquist limit) are configurable.

Specification implemented (and tested): the channel's gain is the magnitude of
a digital Butterworth band-pass of order ``sensor_order`` per edge, with -3 dB
at the two edges, designed at ``sensor_rate`` (``scipy.signal.butter``,
second-order sections). Resampling is polyphase (``scipy.signal.resample_poly``
with its Kaiser anti-aliasing filter), flat to well under 0.1 dB below
0.9 x the new Nyquist frequency. The filter is causal (``sosfilt``), as a real
analogue/digital channel is; its start-up transient lasts about
``1/sensor_band_low`` seconds.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.signal


@dataclass(frozen=True)
class SensorSpec:
    """The channel's specification (all in Hz).

    Attributes
    ----------
    rate : float
        Output sample rate.
    band_low, band_high : float
        -3 dB edges of the band-pass, ``0 < band_low < band_high < rate/2``.
    order : int
        Butterworth order of each edge.
    """

    rate: float = 2200.0
    band_low: float = 10.0
    band_high: float = 1000.0
    order: int = 2

    def __post_init__(self):
        from ridgedyn.config import ConfigError

        if not (self.rate > 0 and np.isfinite(self.rate)):
            raise ConfigError(f"spectrum.sensor_rate must be in (0, 1e+07], got {self.rate!r}")
        if not (0 < self.band_low < self.band_high):
            raise ConfigError(f"spectrum.sensor_band_low must be in (0, spectrum.sensor_band_high={self.band_high:g}), "
                              f"got {self.band_low!r}")
        if not self.band_high < self.rate / 2:
            raise ConfigError(f"spectrum.sensor_band_high must be in (0, {self.rate / 2:g}) (half of "
                              f"spectrum.sensor_rate), got {self.band_high!r}")

    @classmethod
    def from_config(cls, spec_cfg) -> "SensorSpec":
        """Build from a :class:`~ridgedyn.config.SpectrumConfig`."""
        return cls(rate=spec_cfg.sensor_rate, band_low=spec_cfg.sensor_band_low,
                   band_high=spec_cfg.sensor_band_high, order=spec_cfg.sensor_order)

    def sos(self) -> np.ndarray:
        """Band-pass second-order sections at ``rate``, shape (n_sections, 6)."""
        return scipy.signal.butter(self.order, [self.band_low, self.band_high], btype="bandpass",
                                   fs=self.rate, output="sos")

    def gain(self, f) -> np.ndarray:
        """Specified magnitude response |H(f)| (linear) at frequencies ``f`` (Hz, < rate/2)."""
        _, h = scipy.signal.sosfreqz(self.sos(), worN=np.atleast_1d(np.asarray(f, dtype=float)), fs=self.rate)
        return np.abs(h)


class SensorBandWarning(UserWarning):
    """The signal was sampled too slowly to hold the channel's whole pass band."""


def resample(x: np.ndarray, fs: float, rate: float, max_denominator: int = 1000) -> tuple[np.ndarray, float]:
    """Polyphase resampling of ``x`` (n,) from ``fs`` to (about) ``rate`` Hz.

    The ratio is the closest fraction up/down with ``down <= max_denominator``;
    the returned rate is the exact one achieved, ``fs * up / down``.
    """
    ratio = Fraction(rate / fs).limit_denominator(max_denominator)
    if ratio.numerator == 0:
        from ridgedyn.config import ConfigError

        raise ConfigError(f"spectrum.sensor_rate={rate:g} Hz is too far below the signal's {fs:g} Hz "
                          f"(ratio < 1/{max_denominator})")
    if ratio == 1:
        return np.asarray(x, dtype=float), float(fs)
    y = scipy.signal.resample_poly(np.asarray(x, dtype=float), ratio.numerator, ratio.denominator)
    return y, float(fs) * ratio.numerator / ratio.denominator


def apply_sensor(x: np.ndarray, fs: float, spec: SensorSpec) -> tuple[np.ndarray, float]:
    """Pass a signal through the BioTac-like channel.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Signal sampled at ``fs`` (any unit; the channel is unit-gain in its pass band).
    fs : float
        Sample rate of ``x``, Hz.
    spec : SensorSpec
        Channel specification.

    Returns
    -------
    y : ndarray, shape (m,)
        Channel output at the rate returned, same unit as ``x``.
    rate : float
        The achieved output rate (Hz), ``spec.rate`` up to the rational approximation.
    """
    x = np.asarray(x, dtype=float)
    if fs / 2 < spec.band_high:
        warnings.warn(f"the signal's Nyquist frequency ({fs / 2:g} Hz, sampled at {fs:g} Hz) is below the channel's "
                      f"pass band top (spectrum.sensor_band_high = {spec.band_high:g} Hz): resampled to {spec.rate:g} Hz, "
                      f"the channel's output holds nothing above {fs / 2:g} Hz", SensorBandWarning, stacklevel=2)
    mean = float(np.mean(x)) if x.size else 0.0
    y, rate = resample(x - mean, fs, spec.rate)  # the mean is outside the pass band anyway; removing it shortens the transient
    sensor = spec if abs(rate - spec.rate) < 1e-9 * spec.rate else SensorSpec(rate, spec.band_low, spec.band_high, spec.order)
    return scipy.signal.sosfilt(sensor.sos(), y), rate
