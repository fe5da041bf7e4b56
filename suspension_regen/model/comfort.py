"""Ride comfort as ISO 2631-1 (1997) weights it: frequency-weighted RMS acceleration.

Each weighting is the standard's analogue filter (its Annex A): a band limit (a second-order
high pass at ``f1`` and low pass at ``f2``, both of quality ``1/sqrt(2)``), an
acceleration-velocity transition (``f3``, ``f4``, ``Q4``) and, for ``W_k``, an upward step
(``f5``, ``Q5``, ``f6``, ``Q6``):

    H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)          H_l = w2^2 / (s^2 + w2 s / Q1 + w2^2)
    H_t = (1 + s / w3) / (1 + s / (w4 Q4) + s^2 / w4^2)
    H_s = (1 + s / (w5 Q5) + s^2 / w5^2) / (1 + s / (w6 Q6) + s^2 / w6^2) * (w5 / w6)^2

``W_k`` weights vertical acceleration at the seat, ``W_d`` horizontal, ``W_e`` rotational
(pitch and roll) acceleration. A run's signal is weighted by the filter's bilinear transform
at the run's rate (at 1 kHz within 2 % of the analogue filter up to 63 Hz, 3.5 % at 80 Hz),
in blocks that carry the filter's state, so a stream gives the same result as the whole
record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import signal

from suspension_regen.model.arrays import FloatArray


@dataclass(frozen=True)
class Weighting:
    """The corner frequencies (Hz) and qualities of one ISO 2631-1 weighting; ``f5 = None`` has
    no upward step."""

    f1: float
    f2: float
    q1: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None


WEIGHTINGS = {
    "W_k": Weighting(0.4, 100.0, 1.0 / math.sqrt(2.0), 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "W_d": Weighting(0.4, 100.0, 1.0 / math.sqrt(2.0), 2.0, 2.0, 0.63),
    "W_e": Weighting(0.4, 100.0, 1.0 / math.sqrt(2.0), 1.0, 1.0, 0.63),
}
"""ISO 2631-1 (1997) Table A.2: vertical at the seat (``W_k``), horizontal at the seat
(``W_d``), rotational (``W_e``: ``W_d``'s acceleration-velocity transition an octave lower)."""


def analog_filter(name: str) -> tuple[FloatArray, FloatArray]:
    """Numerator and denominator of the weighting ``name`` in descending powers of ``s``.

    Raises:
        KeyError: a weighting not in ``WEIGHTINGS``.
    """
    w = WEIGHTINGS[name]
    w1, w2, w3, w4 = (2.0 * math.pi * f for f in (w.f1, w.f2, w.f3, w.f4))
    numerator = np.polymul([1.0, 0.0, 0.0], [w2 * w2])
    denominator = np.polymul([1.0, w1 / w.q1, w1 * w1], [1.0, w2 / w.q1, w2 * w2])
    numerator = np.polymul(numerator, [1.0 / w3, 1.0])
    denominator = np.polymul(denominator, [1.0 / (w4 * w4), 1.0 / (w4 * w.q4), 1.0])
    if w.f5 is not None and w.f6 is not None and w.q5 is not None and w.q6 is not None:
        w5, w6 = 2.0 * math.pi * w.f5, 2.0 * math.pi * w.f6
        numerator = np.polymul(
            numerator, [(w5 / w6) ** 2 / (w5 * w5), (w5 / w6) ** 2 / (w5 * w.q5), (w5 / w6) ** 2]
        )
        denominator = np.polymul(denominator, [1.0 / (w6 * w6), 1.0 / (w6 * w.q6), 1.0])
    return np.asarray(numerator, dtype=np.float64), np.asarray(denominator, dtype=np.float64)


def analog_gain(name: str, frequency_hz: npt.ArrayLike) -> FloatArray:
    """The weighting's gain at ``frequency_hz``."""
    numerator, denominator = analog_filter(name)
    s = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    return np.asarray(np.abs(np.polyval(numerator, s) / np.polyval(denominator, s)), np.float64)


def digital_filter(name: str, rate_hz: float) -> FloatArray:
    """Second-order sections of the weighting at ``rate_hz`` (bilinear transform)."""
    numerator, denominator = analog_filter(name)
    zeros, poles, gain = signal.tf2zpk(numerator, denominator)
    z, p, k = signal.bilinear_zpk(zeros, poles, gain, rate_hz)
    return np.asarray(signal.zpk2sos(z, p, k), dtype=np.float64)


def digital_gain(name: str, rate_hz: float, frequency_hz: npt.ArrayLike) -> FloatArray:
    """The gain of :func:`digital_filter` at ``frequency_hz``."""
    _, response = signal.sosfreqz(
        digital_filter(name, rate_hz), worN=np.asarray(frequency_hz, dtype=float), fs=rate_hz
    )
    return np.asarray(np.abs(response), dtype=np.float64)


class WeightedRms:
    """The weighted RMS of a signal fed in consecutive blocks (the filter's state carried over)."""

    def __init__(self, name: str, rate_hz: float) -> None:
        self.sections = digital_filter(name, rate_hz)
        self.state = np.zeros((self.sections.shape[0], 2))
        self.squares = 0.0
        self.samples = 0

    def add_array(self, values: FloatArray) -> None:
        """The next samples."""
        if values.size == 0:
            return
        weighted, self.state = signal.sosfilt(self.sections, values, zi=self.state)
        self.squares += float(np.dot(weighted, weighted))
        self.samples += int(values.size)

    @property
    def rms(self) -> float:
        """The weighted RMS so far (NaN before any sample)."""
        return math.sqrt(self.squares / self.samples) if self.samples else math.nan
