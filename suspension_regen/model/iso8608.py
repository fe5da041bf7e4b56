"""ISO 8608 road roughness: grade table, displacement PSD, estimation and classification.

The displacement PSD is one-sided and spatial, ``Gq(n) = Gq(n0) (n / n0)^-W`` with
``W = 2`` and ``n0 = 0.1 m^-1`` (paper Table 1, Eq. 2).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np

REFERENCE_SPATIAL_FREQUENCY_PER_M = 0.1
WAVINESS = 2.0
#: Band over which ISO 8608 fits and classifies a measured profile (m^-1).
CLASSIFICATION_BAND_PER_M = (0.011, 2.83)


@dataclass(frozen=True)
class RoadGrade:
    """One ISO 8608 class: bounds and nominal value of Gq(n0) in m^3."""

    letter: str
    lower_m3: float
    nominal_m3: float
    upper_m3: float


def _load_grades() -> dict[str, RoadGrade]:
    text = resources.files("suspension_regen.data").joinpath("iso8608_grades.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    scale = 1e-6
    return {
        row["grade"]: RoadGrade(
            letter=row["grade"],
            lower_m3=float(row["lower"]) * scale,
            nominal_m3=float(row["geometric_mean"]) * scale,
            upper_m3=float(row["upper"]) * scale,
        )
        for row in rows
    }


GRADES: dict[str, RoadGrade] = _load_grades()


def grade(letter: str) -> RoadGrade:
    """Return the ISO 8608 grade named by ``letter`` (A-H).

    Raises:
        ValueError: the letter is not an ISO 8608 grade.
    """
    try:
        return GRADES[letter]
    except KeyError:
        raise ValueError(
            f"unknown ISO 8608 grade {letter!r}; allowed: {', '.join(GRADES)}"
        ) from None


def spatial_psd_m3(spatial_frequency_per_m: np.ndarray, roughness_m3: float) -> np.ndarray:
    """ISO 8608 one-sided spatial displacement PSD Gq(n) in m^3."""
    n = np.asarray(spatial_frequency_per_m, dtype=float)
    return roughness_m3 * (n / REFERENCE_SPATIAL_FREQUENCY_PER_M) ** -WAVINESS


@dataclass(frozen=True)
class WelchPlan:
    """How a profile of a given spacing and length is estimated: Welch segment and fit band."""

    spacing_m: float
    segment_length: int
    low_per_m: float
    high_per_m: float


def welch_plan(
    spacing_m: float, samples: int, band_per_m: tuple[float, float] = CLASSIFICATION_BAND_PER_M
) -> WelchPlan:
    """The segment length and band for ``samples`` heights ``spacing_m`` apart.

    The band is narrowed where the profile cannot resolve it: above, to a quarter of the
    spatial Nyquist frequency (sampling aliasing stays small); below, to eight Welch bins,
    with Welch segments no longer than a quarter of the profile.

    Raises:
        ValueError: the spacing is not positive, or the profile is too short to resolve any band
            around n0.
    """
    if not (np.isfinite(spacing_m) and spacing_m > 0.0):
        raise ValueError(f"spacing_m must be a positive finite distance, got {spacing_m!r}")
    low, high = band_per_m
    high = min(high, 0.25 / spacing_m)
    wanted = 2 ** int(np.ceil(np.log2(8.0 / (low * spacing_m))))
    affordable = 2 ** int(np.floor(np.log2(max(samples // 4, 1))))
    segment_length = min(wanted, affordable)
    low = max(low, 8.0 / (segment_length * spacing_m))
    if (
        low > 0.5 * REFERENCE_SPATIAL_FREQUENCY_PER_M
        or high < 2.0 * REFERENCE_SPATIAL_FREQUENCY_PER_M
    ):
        raise ValueError(
            f"a profile of {samples * spacing_m:.1f} m sampled every {spacing_m} m cannot "
            f"resolve the band around n0 = {REFERENCE_SPATIAL_FREQUENCY_PER_M} m^-1; it needs "
            f"at least {4 * 8.0 / (0.5 * REFERENCE_SPATIAL_FREQUENCY_PER_M):.0f} m "
            f"sampled at most every {1.0 / (8.0 * REFERENCE_SPATIAL_FREQUENCY_PER_M):.2f} m"
        )
    return WelchPlan(spacing_m, segment_length, low, high)


class StreamingWelch:
    """Welch's averaged periodogram of heights fed in order, in memory of one segment.

    The same estimate as ``scipy.signal.welch(heights, fs, nperseg, detrend="linear",
    scaling="density")``: periodic Hann window, half-overlapping segments, each detrended by
    its least-squares line, one-sided.
    """

    def __init__(self, plan: WelchPlan) -> None:
        self.plan = plan
        n = plan.segment_length
        self._window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
        self._centred = np.arange(n) - 0.5 * (n - 1)
        self._centred_norm = float(np.sum(self._centred**2))
        self._pending: list[float] = []
        self._sum = np.zeros(n // 2 + 1)
        self.segments = 0

    def feed(self, heights_m: np.ndarray | list[float]) -> None:
        """Take the next heights (one or many)."""
        self._pending.extend(np.asarray(heights_m, dtype=float).ravel().tolist())
        n = self.plan.segment_length
        step = n - n // 2
        while len(self._pending) >= n:
            segment = np.asarray(self._pending[:n])
            slope = float(np.dot(self._centred, segment)) / self._centred_norm
            residual = segment - float(np.mean(segment)) - slope * self._centred
            self._sum += np.abs(np.fft.rfft(self._window * residual)) ** 2
            self.segments += 1
            del self._pending[:step]

    def psd(self) -> tuple[np.ndarray, np.ndarray]:
        """Spatial frequencies (1/m) and the one-sided PSD (m^3) of the segments so far."""
        n = self.plan.segment_length
        fs = 1.0 / self.plan.spacing_m
        scale = 1.0 / (fs * float(np.sum(self._window**2)) * max(self.segments, 1))
        psd = self._sum * scale
        psd[1 : (n + 1) // 2] *= 2.0
        return np.fft.rfftfreq(n, d=self.plan.spacing_m), psd

    def roughness_m3(self) -> float:
        """Gq(n0): the PSD scaled by ``(n / n0)^W`` and averaged over the plan's band."""
        if self.segments == 0:
            raise ValueError("no whole Welch segment yet")
        n, psd = self.psd()
        in_band = (n >= self.plan.low_per_m) & (n <= self.plan.high_per_m)
        scaled = psd[in_band] * (n[in_band] / REFERENCE_SPATIAL_FREQUENCY_PER_M) ** WAVINESS
        return float(np.mean(scaled))


def estimate_roughness_m3(
    heights_m: np.ndarray,
    spacing_m: float,
    band_per_m: tuple[float, float] = CLASSIFICATION_BAND_PER_M,
) -> float:
    """Estimate Gq(n0) of a road profile sampled at equal distances.

    A Welch estimate of the one-sided spatial PSD (:class:`StreamingWelch`) is scaled by
    ``(n / n0)^W`` and averaged over ``band_per_m``, narrowed as :func:`welch_plan` says.

    Args:
        heights_m: road heights, one per ``spacing_m`` of travel.
        spacing_m: distance between samples.
        band_per_m: spatial-frequency band to fit over.

    Returns:
        The estimated roughness coefficient Gq(n0) in m^3.

    Raises:
        ValueError: the spacing is not positive, or the profile is too short to
            resolve any band around n0.
    """
    heights = np.asarray(heights_m, dtype=float)
    welch = StreamingWelch(welch_plan(spacing_m, heights.size, band_per_m))
    welch.feed(heights)
    return welch.roughness_m3()


def classify(roughness_m3: float) -> str:
    """Name the ISO 8608 grade whose bounds contain ``roughness_m3``.

    Values below grade A's lower bound are grade A, above grade H's upper bound grade H.
    """
    letters = list(GRADES)
    for letter in letters:
        if roughness_m3 < GRADES[letter].upper_m3:
            return letter
    return letters[-1]
