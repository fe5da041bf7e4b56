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

from suspension_regen.model.arrays import FloatArray
from suspension_regen.model.compiled import kernel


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


def analog_sections(name: str) -> list[tuple[FloatArray, FloatArray]]:
    """The weighting ``name`` as the product of its second-order factors, each as numerator and
    denominator quadratics in descending powers of ``s``: ``H_h``, ``H_l``, ``H_t`` (and ``H_s``).

    Raises:
        KeyError: a weighting not in ``WEIGHTINGS``.
    """
    w = WEIGHTINGS[name]
    w1, w2, w3, w4 = (2.0 * math.pi * f for f in (w.f1, w.f2, w.f3, w.f4))
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / w.q1, w1 * w1]),
        ([0.0, 0.0, w2 * w2], [1.0, w2 / w.q1, w2 * w2]),
        ([0.0, 1.0 / w3, 1.0], [1.0 / (w4 * w4), 1.0 / (w4 * w.q4), 1.0]),
    ]
    if w.f5 is not None and w.f6 is not None and w.q5 is not None and w.q6 is not None:
        w5, w6 = 2.0 * math.pi * w.f5, 2.0 * math.pi * w.f6
        step = (w5 / w6) ** 2
        sections.append(
            (
                [step / (w5 * w5), step / (w5 * w.q5), step],
                [1.0 / (w6 * w6), 1.0 / (w6 * w.q6), 1.0],
            )
        )
    return [(np.array(b, dtype=np.float64), np.array(a, dtype=np.float64)) for b, a in sections]


def analog_filter(name: str) -> tuple[FloatArray, FloatArray]:
    """Numerator and denominator of the weighting ``name`` in descending powers of ``s``.

    Raises:
        KeyError: a weighting not in ``WEIGHTINGS``.
    """
    numerator, denominator = np.array([1.0]), np.array([1.0])
    for b, a in analog_sections(name):
        numerator, denominator = np.polymul(numerator, b), np.polymul(denominator, a)
    return np.trim_zeros(numerator, "f"), np.trim_zeros(denominator, "f")


def analog_gain(name: str, frequency_hz: npt.ArrayLike) -> FloatArray:
    """The weighting's gain at ``frequency_hz``."""
    numerator, denominator = analog_filter(name)
    s = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    return np.asarray(np.abs(np.polyval(numerator, s) / np.polyval(denominator, s)), np.float64)


def digital_filter(name: str, rate_hz: float) -> FloatArray:
    """Second-order sections ``[b0, b1, b2, 1, a1, a2]`` of the weighting at ``rate_hz``: each of
    its analogue factors under the bilinear transform ``s = 2 f_s (z - 1) / (z + 1)``."""
    k = 2.0 * rate_hz
    rows = []
    for b, a in analog_sections(name):
        digital = []
        for c2, c1, c0 in (b, a):
            digital.append(
                [c2 * k * k + c1 * k + c0, 2.0 * (c0 - c2 * k * k), c2 * k * k - c1 * k + c0]
            )
        (b0, b1, b2), (a0, a1, a2) = digital
        rows.append([b0 / a0, b1 / a0, b2 / a0, 1.0, a1 / a0, a2 / a0])
    return np.array(rows, dtype=np.float64)


def digital_gain(name: str, rate_hz: float, frequency_hz: npt.ArrayLike) -> FloatArray:
    """The gain of :func:`digital_filter` at ``frequency_hz``."""
    z_inverse = np.exp(-2j * math.pi * np.asarray(frequency_hz, dtype=float) / rate_hz)
    response = np.ones_like(z_inverse)
    for b0, b1, b2, _, a1, a2 in digital_filter(name, rate_hz):
        response *= (b0 + z_inverse * (b1 + z_inverse * b2)) / (
            1.0 + z_inverse * (a1 + z_inverse * a2)
        )
    return np.asarray(np.abs(response), dtype=np.float64)


@kernel
def filter_sections(sections: FloatArray, values: FloatArray, state: FloatArray) -> FloatArray:
    """``values`` through the second-order ``sections`` in turn (transposed direct form II),
    from and into ``state`` (one row of two per section)."""
    out = values.copy()
    for i in range(out.size):
        x = out[i]
        for row in range(sections.shape[0]):
            y = sections[row, 0] * x + state[row, 0]
            state[row, 0] = sections[row, 1] * x - sections[row, 4] * y + state[row, 1]
            state[row, 1] = sections[row, 2] * x - sections[row, 5] * y
            x = y
        out[i] = x
    return out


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
        weighted = filter_sections(self.sections, np.asarray(values, dtype=np.float64), self.state)
        self.squares += float(np.dot(weighted, weighted))
        self.samples += int(values.size)

    @property
    def rms(self) -> float:
        """The weighted RMS so far (NaN before any sample)."""
        return math.sqrt(self.squares / self.samples) if self.samples else math.nan
