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


def estimate_roughness_m3(
    heights_m: np.ndarray,
    spacing_m: float,
    band_per_m: tuple[float, float] = CLASSIFICATION_BAND_PER_M,
) -> float:
    """Estimate Gq(n0) of a road profile sampled at equal distances.

    A Welch estimate of the one-sided spatial PSD is scaled by ``(n / n0)^W`` and
    averaged over ``band_per_m``. The band is narrowed where the profile cannot
    resolve it: above, to a quarter of the spatial Nyquist frequency (sampling
    aliasing stays small); below, to eight Welch bins, with Welch segments no longer
    than a quarter of the profile.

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
    if not (np.isfinite(spacing_m) and spacing_m > 0.0):
        raise ValueError(f"spacing_m must be a positive finite distance, got {spacing_m!r}")
    low, high = band_per_m
    high = min(high, 0.25 / spacing_m)
    wanted = 2 ** int(np.ceil(np.log2(8.0 / (low * spacing_m))))
    affordable = 2 ** int(np.floor(np.log2(max(heights.size // 4, 1))))
    segment_length = min(wanted, affordable)
    low = max(low, 8.0 / (segment_length * spacing_m))
    if (
        low > 0.5 * REFERENCE_SPATIAL_FREQUENCY_PER_M
        or high < 2.0 * REFERENCE_SPATIAL_FREQUENCY_PER_M
    ):
        raise ValueError(
            f"a profile of {heights.size * spacing_m:.1f} m sampled every {spacing_m} m cannot "
            f"resolve the band around n0 = {REFERENCE_SPATIAL_FREQUENCY_PER_M} m^-1; it needs "
            f"at least {4 * 8.0 / (0.5 * REFERENCE_SPATIAL_FREQUENCY_PER_M):.0f} m "
            f"sampled at most every {1.0 / (8.0 * REFERENCE_SPATIAL_FREQUENCY_PER_M):.2f} m"
        )
    from scipy import signal  # only estimation needs it: a node never pays its import

    n, psd = signal.welch(
        heights, fs=1.0 / spacing_m, nperseg=segment_length, detrend="linear", scaling="density"
    )
    in_band = (n >= low) & (n <= high)
    scaled = psd[in_band] * (n[in_band] / REFERENCE_SPATIAL_FREQUENCY_PER_M) ** WAVINESS
    return float(np.mean(scaled))


def classify(roughness_m3: float) -> str:
    """Name the ISO 8608 grade whose bounds contain ``roughness_m3``.

    Values below grade A's lower bound are grade A, above grade H's upper bound grade H.
    """
    letters = list(GRADES)
    for letter in letters:
        if roughness_m3 < GRADES[letter].upper_m3:
            return letter
    return letters[-1]
