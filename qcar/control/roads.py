"""Road inputs: ISO 8608 spectra, seeded random roads as sums of sinusoids,
and a cosine bump."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qcar import standards

__all__ = ["iso8608_psd", "road_psd", "Road", "random_road", "cosine_bump"]


def _road_class(road_class: str) -> float:
    if road_class not in standards.ISO8608_GD_N0:
        raise ValueError(f"road class must be one of {sorted(standards.ISO8608_GD_N0)}, got {road_class!r}")
    return standards.ISO8608_GD_N0[road_class]


def iso8608_psd(n, road_class: str) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-2`` (m^3) of a
    class's geometric mean, at spatial frequencies ``n`` (cycles/m).

    Examples
    --------
    >>> from qcar.control import iso8608_psd
    >>> float(iso8608_psd(0.1, "A"))
    1.6e-05
    """
    n = np.asarray(n, dtype=float)
    return _road_class(road_class) * (n / standards.ISO8608_N0) ** -standards.ISO8608_WAVINESS


def road_psd(frequency, road_class: str, speed: float) -> np.ndarray:
    """One-sided temporal PSD of the road displacement (m^2/Hz) at
    ``frequency`` (Hz) when driving at ``speed`` (m/s): ``Gd(f / v) / v``.

    Examples
    --------
    >>> from qcar.control import road_psd
    >>> float(road_psd(2.0, "A", 20.0))  # n = 0.1 cycles/m: Gd(n0) / v
    8e-07
    """
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be positive (m/s), got {speed!r}")
    return iso8608_psd(np.asarray(frequency, dtype=float) / speed, road_class) / speed


def _band_power(lo, hi, road_class: str, speed: float) -> np.ndarray:
    """``integral of road_psd(f) df`` from ``lo`` to ``hi`` (Hz), analytic: m^2."""
    w, n0 = standards.ISO8608_WAVINESS, standards.ISO8608_N0
    scale = _road_class(road_class) * (n0 * speed) ** w / speed  # G(f) = scale f^-w
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    if w == 1.0:
        return scale * np.log(hi / lo)
    return scale * (lo ** (1 - w) - hi ** (1 - w)) / (w - 1)


@dataclass(frozen=True)
class Road:
    """A road input as a time history ``w`` (m) at times ``t`` (s).

    Random roads (:func:`random_road`) are periodic with period ``t[-1] +
    dt``, built from sinusoids at ``frequencies`` (Hz) with ``amplitudes``
    (m) and ``phases`` (rad); ``band`` (Hz) is the frequency range of their
    PSD, ``psd(f)`` (m^2/Hz). A bump has no spectrum (``band`` None).
    """

    t: np.ndarray
    w: np.ndarray
    description: str
    road_class: str | None = None
    speed: float | None = None
    band: tuple | None = None
    frequencies: np.ndarray | None = field(default=None, repr=False)
    amplitudes: np.ndarray | None = field(default=None, repr=False)
    phases: np.ndarray | None = field(default=None, repr=False)

    @property
    def periodic(self) -> bool:
        return self.band is not None

    def psd(self, frequency) -> np.ndarray:
        """The road's one-sided displacement PSD (m^2/Hz) inside its band, 0 outside."""
        if not self.periodic:
            raise ValueError(f"{self.description}: a bump has no spectrum")
        f = np.asarray(frequency, dtype=float)
        inside = (f >= self.band[0]) & (f <= self.band[1])
        return np.where(inside, road_psd(np.where(inside, f, 1.0), self.road_class, self.speed), 0.0)


def random_road(road_class: str, speed: float, duration: float = 20.0, rate: float = 2000.0,
                seed: int = 0) -> Road:
    """A seeded ISO 8608 random road of class ``road_class`` driven at ``speed``.

    A sum of sinusoids at the frequencies ``f = k / duration`` that tile the
    ISO 8608 band (:data:`qcar.standards.ISO8608_BAND` times ``speed``), each
    of amplitude ``sqrt(2 P)``, with ``P`` the PSD's integral over its bin
    ``f +- df / 2`` (within the band), and a random phase from
    ``numpy.random.default_rng(seed)``. The history is periodic over
    ``duration`` and its mean square is exactly the PSD's integral over the
    band, without statistical scatter.

    Parameters
    ----------
    road_class : {"A", ..., "H"}
    speed : float
        m/s.
    duration : float
        s, the period; the frequency step is ``1 / duration``.
    rate : float
        Samples per second.
    seed : int

    Returns
    -------
    Road

    Examples
    --------
    >>> import numpy as np
    >>> from qcar.control import random_road
    >>> road = random_road("C", 20.0, seed=3)
    >>> f"{np.sqrt(np.mean(road.w**2)) * 1e3:.1f} mm RMS"
    '15.2 mm RMS'
    """
    _road_class(road_class)
    if not (duration > 0 and rate > 0):
        raise ValueError(f"duration and rate must be positive, got {duration!r} s and {rate!r} Hz")
    n = int(round(duration * rate))
    band = (standards.ISO8608_BAND[0] * speed, standards.ISO8608_BAND[1] * speed)
    if band[1] >= rate / 2:
        raise ValueError(f"random_road: the band reaches {band[1]:.1f} Hz, above the Nyquist frequency "
                         f"{rate / 2:g} Hz; raise rate")
    df = 1.0 / duration
    k = np.arange(max(1, int(round(band[0] / df))), int(round(band[1] / df)) + 1)
    if k.size < 2:
        raise ValueError("random_road: fewer than two frequencies of the grid fall in the band; make duration "
                         "longer")
    f = k * df
    lo, hi = np.maximum(f - df / 2, band[0]), np.minimum(f + df / 2, band[1])
    amplitudes = np.sqrt(2.0 * _band_power(lo, hi, road_class, speed))
    phases = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, k.size)
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[k] = 0.5 * n * amplitudes * np.exp(1j * phases)
    w = np.fft.irfft(spectrum, n)
    return Road(t=np.arange(n) / rate, w=w, description=f"ISO 8608 class {road_class} at {speed:g} m/s",
                road_class=road_class, speed=float(speed), band=band, frequencies=f,
                amplitudes=amplitudes, phases=phases)


def cosine_bump(height: float = 0.05, length: float = 0.5, speed: float = 10.0, duration: float = 2.0,
                rate: float = 2000.0, start: float = 0.1) -> Road:
    """A cosine bump ``w = height (1 - cos(2 pi x / length)) / 2`` for
    ``0 <= x <= length``, met at time ``start`` (s) at ``speed`` (m/s).

    Examples
    --------
    >>> from qcar.control import cosine_bump
    >>> bump = cosine_bump()
    >>> f"{bump.w.max() * 1e3:.1f} mm"
    '50.0 mm'
    """
    if not (height > 0 and length > 0 and speed > 0):
        raise ValueError("cosine_bump: height, length and speed must be positive")
    t = np.arange(int(round(duration * rate)) + 1) / rate
    x = speed * (t - start)
    w = np.where((x >= 0) & (x <= length), 0.5 * height * (1.0 - np.cos(2 * np.pi * x / length)), 0.0)
    return Road(t=t, w=w, description=f"{1e3 * height:g} mm, {length:g} m cosine bump at {speed:g} m/s",
                speed=float(speed))
